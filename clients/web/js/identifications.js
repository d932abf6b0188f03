// Identifications list, and an identification page: AF/FRF/IF/voltage FRF magnitude and phase,
// coherence, hydraulic parameters, approval history, and Approve for engineer tokens.
import { get, post, hasRole, fmt, esc, pill, when } from "./api.js";
import { viewRoot, fleet, isForeign, tableQuery, tablePicker, tableCell } from "./api.js";
import { bode, linePlot, destroy, COLORS } from "./plots.js";

export function mountIdentifications(main) {
  main = viewRoot(main); // a detached root stays valid for late async updates
  main.innerHTML = `<div class="card"><div class="row"><h2 style="margin:0">Identifications</h2>
    <select id="ids-table-select" title="which tables' identifications"></select></div>
    <table id="ids-table"><thead><tr><th class="num">id</th><th class="col-table">table</th><th>status</th><th></th><th>created</th><th>by</th>
    <th class="num">blocks × s</th><th>band Hz</th><th>estimator</th><th class="num">min coherence</th></tr></thead><tbody></tbody></table>
    <p class="error" id="ids-error"></p></div>`;
  const $ = (i) => main.querySelector("#" + i);
  async function load() {
    try {
      const page = await get(`/api/v1/identifications?limit=100&offset=0${tableQuery()}`);
      const items = (page.items || []).slice().sort((a, b) => b.id - a.id);
      $("ids-table").querySelector("tbody").innerHTML = items.map((i) => {
        const q = i.quality || {}, r = i.request || {};
        return `<tr class="clickable" data-id="${i.id}"><td class="num">${i.id}</td>${tableCell(i)}<td>${pill(i.status)}</td>
          <td>${i.approved ? pill("approved") : ""}</td><td>${when(i.created_at)}</td><td>${esc(i.created_by)}</td>
          <td class="num">${r.blocks ?? "–"} × ${r.block_duration_s ?? "–"}</td><td>${(r.band_hz || []).join("–")}</td>
          <td>${esc(r.estimator || "")}</td><td class="num">${fmt(q.min_coherence_in_band)}</td></tr>`;
      }).join("") || `<tr><td colspan="10" class="muted">none yet</td></tr>`;
    } catch (e) { $("ids-error").textContent = e.message; }
  }
  $("ids-table").onclick = (ev) => {
    const tr = ev.target.closest("tr[data-id]");
    if (tr) location.hash = `#/identifications/${tr.dataset.id}`;
  };
  tablePicker($("ids-table-select"), $("ids-table"), load);
  load();
  const timer = setInterval(load, 3000);
  return () => clearInterval(timer);
}

const FUNCS = [["af", "AF", "(m/s²)/N"], ["frf", "FRF", "(m/s²)/(N/s)"], ["if", "IF", "(N/s)/(m/s²)"], ["voltage_frf", "voltage FRF", "(m/s²)/V"]];

export function mountIdentification(main, id) {
  main = viewRoot(main); // a detached root stays valid for late async updates
  main.innerHTML = `<div class="card"><div class="row"><h2 style="margin:0">Identification ${id}</h2><span id="id-status"></span><span id="id-table"></span>
    <button class="approve" id="id-approve" hidden>Approve</button><a href="#/identifications" style="margin-left:auto">all identifications</a></div>
    <div class="grid" style="margin-top:10px"><dl class="kv" id="id-info"></dl><dl class="kv" id="id-quality"></dl><dl class="kv" id="id-params"></dl></div>
    <h3 style="margin-top:12px">Approvals</h3><div id="id-approvals" class="muted">none</div>
    <p class="error" id="id-error"></p></div>
    <div class="card plots" id="id-plots"><div class="muted" id="id-note">loading spectra…</div></div>`;
  const $ = (i) => main.querySelector("#" + i);
  const plots = [];
  let timer = null;

  async function load() {
    try {
      const i = await get(`/api/v1/identifications/${id}`);
      $("id-status").innerHTML = pill(i.status) + (i.approved ? " " + pill("approved") : "");
      // Approve only for an engineer token, and only where the server would accept it.
      // ... and only for this server's table: another table approves its own hydraulics.
      $("id-approve").hidden = isForeign(i) || !(hasRole("engineer") && i.status === "completed" && !i.approved);
      $("id-table").innerHTML = isForeign(i)
        ? `<span class="foreign-note" id="id-foreign">table ${esc(i.table_name)} · read-only here</span>`
        : `<span class="muted">table ${esc(i.table_name || fleet.own || "")}</span>`;
      const r = i.request || {};
      $("id-info").innerHTML = [["created", `${when(i.created_at)} by ${esc(i.created_by)}`], ["started", when(i.started_at)],
        ["finished", when(i.finished_at)], ["blocks", `${r.blocks ?? "–"} × ${r.block_duration_s ?? "–"} s`],
        ["band", `${(r.band_hz || []).join("–")} Hz`], ["amplitude", `${fmt(r.amplitude_v)} V`], ["estimator", esc(r.estimator || "–")],
        ["duty cycle", fmt(r.duty_cycle, 2)], ["noise", r.simulation ? String(!!r.simulation.noise) : "–"],
        ["error", esc(i.error || "–")]].map(([k, v]) => `<dt>${k}</dt><dd>${v}</dd>`).join("");
      $("id-quality").innerHTML = Object.entries(i.quality || {}).map(([k, v]) =>
        `<dt>${esc(k)}</dt><dd>${Array.isArray(v) ? v.map((x) => fmt(x)).join("–") : fmt(v, 4)}</dd>`).join("");
      $("id-params").innerHTML = Object.entries(i.hydraulic_parameters || {}).map(([k, v]) =>
        `<dt>${esc(k)}</dt><dd>${fmt(v, 4)}</dd>`).join("");
      $("id-approvals").innerHTML = (i.approvals || []).length ? `<table><tr><th>approved by</th><th>at</th><th>superseded</th></tr>` +
        i.approvals.map((a) => `<tr><td>${esc(a.approved_by)}</td><td>${when(a.approved_at)}</td><td>${when(a.superseded_at)}</td></tr>`).join("") + `</table>` : "none";
      if (i.status === "completed") {
        clearInterval(timer); timer = null;
        if (!plots.length) await drawSpectra(i);
      } else if (["queued", "running"].includes(i.status)) {
        $("id-note").textContent = "identification in progress…";
        if (!timer) timer = setInterval(load, 1000);
      } else {
        $("id-note").textContent = `no spectra (${i.status})`;
      }
    } catch (e) { $("id-error").textContent = e.message; }
  }

  async function drawSpectra(ident) {
    const frf = await get(`/api/v1/identifications/${id}/frf`);
    const box = $("id-plots");
    box.innerHTML = "";
    const band = (ident.quality || {}).band_hz;
    for (const [key, label, unit] of FUNCS) {
      const h = frf[key];
      if (!h || !h.re) continue;
      const title = document.createElement("div"); title.className = "plot-title";
      title.textContent = `${label} ${(frf.units || {})[key] || unit}: magnitude and phase`;
      const m = document.createElement("div"), p = document.createElement("div");
      m.className = p.className = "plot";
      m.dataset.func = key;
      box.append(title, m, p);
      plots.push(...bode(m, p, frf.freq_hz, [{ ...h, label, stroke: key === "if" ? COLORS.meas : COLORS.ref }],
        { magLabel: `|${label}|`, sync: "frf", height: 200 }));
    }
    if (frf.coherence) {
      const title = document.createElement("div"); title.className = "plot-title";
      title.textContent = `coherence${band ? ` (band ${band.join("–")} Hz)` : ""}`;
      const el = document.createElement("div"); el.className = "plot";
      box.append(title, el);
      const keep = frf.freq_hz.map((f, k) => (f > 0 ? k : -1)).filter((k) => k >= 0);
      plots.push(linePlot(el, [{ label: "γ²", stroke: COLORS.coh }], [keep.map((k) => frf.freq_hz[k]), keep.map((k) => frf.coherence[k])],
        { logX: true, xLabel: "Hz", yLabel: "coherence", yRange: [0, 1.05], sync: "frf", height: 180 }));
    }
  }

  $("id-approve").onclick = async () => {
    $("id-approve").disabled = true;
    try { await post(`/api/v1/identifications/${id}/approve`); await load(); } catch (e) { $("id-error").textContent = e.message; }
    $("id-approve").disabled = false;
  };
  load();
  return () => { clearInterval(timer); plots.forEach(destroy); };
}
