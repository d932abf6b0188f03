// Runs list with metrics, and a run page with its archived signals plotted.
import { get, post, hasRole, fmt, esc, pill, when } from "./api.js";
import { viewRoot, fleet, isForeign, tableQuery, tablePicker, tableCell } from "./api.js";
import { linePlot, destroy, COLORS } from "./plots.js";

const specNames = new Map();
async function specName(id) {
  if (!specNames.has(id)) {
    specNames.set(id, get(`/api/v1/specs/${id}`).then((s) => s.name).catch(() => `spec ${id}`));
  }
  return specNames.get(id);
}

export function mountRuns(main) {
  main = viewRoot(main); // a detached root stays valid for late async updates
  main.innerHTML = `<div class="card"><div class="row"><h2 style="margin:0">Runs</h2>
    <span class="muted" id="runs-total"></span><select id="runs-table-select" title="which tables' runs"></select>
    <span style="margin-left:auto" class="row"><button id="runs-prev">‹</button><button id="runs-next">›</button></span></div>
    <table id="runs-table"><thead><tr><th class="num">id</th><th class="col-table">table</th><th>spec</th><th>status</th><th class="num">level dB</th>
    <th>created</th><th class="num">duration s</th><th class="num">RMS error m/s²</th><th class="num">peak error m/s²</th>
    <th class="num">peak x mm</th><th>acceptance</th><th>abort</th></tr></thead><tbody></tbody></table>
    <p class="error" id="runs-error"></p></div>`;
  const $ = (id) => main.querySelector("#" + id);
  let offset = 0, stopped = false;
  const limit = 25;

  async function load() {
    try {
      const page = await get(`/api/v1/runs?limit=${limit}&offset=${offset}${tableQuery()}`);
      const items = (page.items || []).slice().sort((a, b) => b.id - a.id);
      const names = await Promise.all(items.map((r) => specName(r.spec_id)));
      $("runs-total").textContent = `${offset + 1}–${offset + items.length} of ${page.total}`;
      $("runs-table").querySelector("tbody").innerHTML = items.map((r, i) => {
        const m = r.metrics || {};
        const acc = verdictPill(r);
        return `<tr class="clickable" data-id="${r.id}" data-run-id="${r.id}">
          <td class="num">${r.id}</td>${tableCell(r)}<td>${esc(names[i])} <span class="muted">#${r.spec_id}</span></td>
          <td>${pill(r.status)}${r.status === "running" ? ` ${Math.round(100 * (r.progress || 0))}%` : ""}</td>
          <td class="num">${fmt(r.level_db, 1)}</td><td>${when(r.created_at)}</td>
          <td class="num">${fmt(m.duration_s, 2)}</td>
          <td class="num rms" data-rms="${m.accel_error_rms_m_s2 ?? ""}">${fmt(m.accel_error_rms_m_s2, 4)}</td>
          <td class="num">${fmt(m.accel_error_peak_m_s2, 3)}</td>
          <td class="num">${m.peak_displacement_m === undefined || m.peak_displacement_m === null ? "–" : fmt(1e3 * m.peak_displacement_m, 2)}</td>
          <td>${acc}</td><td>${esc(r.abort_reason || "")}</td></tr>`;
      }).join("") || `<tr><td colspan="12" class="muted">no runs yet</td></tr>`;
      $("runs-prev").disabled = offset === 0;
      $("runs-next").disabled = offset + limit >= page.total;
      $("runs-error").textContent = "";
    } catch (e) { $("runs-error").textContent = e.message; }
  }
  $("runs-table").onclick = (ev) => {
    const tr = ev.target.closest("tr[data-id]");
    if (tr) location.hash = `#/runs/${tr.dataset.id}`;
  };
  $("runs-prev").onclick = () => { offset = Math.max(0, offset - limit); load(); };
  $("runs-next").onclick = () => { offset += limit; load(); };
  tablePicker($("runs-table-select"), $("runs-table"), () => { offset = 0; load(); });
  load();
  const timer = setInterval(() => { if (!stopped) load(); }, 2000);
  return () => { stopped = true; clearInterval(timer); };
}

/** The server's verdict (metrics.acceptance, issue 12): a run that did not complete is
 *  "incomplete" and never passes; the reasons are the pill's tooltip. */
export function verdictPill(r) {
  const m = r.metrics || {};
  if (r.status === "queued" || r.status === "running") return "–";
  const why = ((m.acceptance || {}).reasons || []).join("; ") ||
    (r.status !== "completed" ? `${r.status}${r.abort_detail || r.error ? ": " + (r.abort_detail || r.error) : ""}` : "");
  const tagged = (word) => `<span class="pill fail verdict" title="${esc(why)}">${word}</span>`;
  if (r.status !== "completed") return tagged("incomplete");
  if (m.acceptance_passed === undefined || m.acceptance_passed === null) return "–";
  return m.acceptance_passed ? `<span class="pill pass verdict">pass</span>` : tagged("fail");
}

export function mountRun(main, id) {
  main = viewRoot(main); // a detached root stays valid for late async updates
  main.innerHTML = `<div class="card"><div class="row"><h2 style="margin:0">Run ${id}</h2><span id="run-status"></span><span id="run-table"></span>
    <button class="danger" id="run-abort" hidden>Abort</button><a href="#/runs" style="margin-left:auto">all runs</a></div>
    <div class="grid" style="margin-top:10px"><dl class="kv" id="run-info"></dl><dl class="kv" id="run-metrics"></dl>
    <div><table id="run-bands"><thead><tr><th>band Hz</th><th class="num">RMS error m/s²</th></tr></thead><tbody></tbody></table></div></div>
    <p class="error" id="run-error"></p></div>
    <div class="card plots" id="run-plots"><div class="muted" id="run-plot-note">loading signals…</div></div>`;
  const $ = (i) => main.querySelector("#" + i);
  const plots = [];
  let timer = null, stopped = false;

  async function load() {
    try {
      const r = await get(`/api/v1/runs/${id}`);
      const spec = await get(`/api/v1/specs/${r.spec_id}`).catch(() => null);
      const m = r.metrics || {};
      $("run-status").innerHTML = pill(r.status) + (r.status === "running" ? ` ${Math.round(100 * (r.progress || 0))}%` : "");
      // Another table's run is read-only here: only its own server can abort it.
      $("run-abort").hidden = isForeign(r) || !(hasRole("operator") && (r.status === "running" || r.status === "queued"));
      $("run-table").innerHTML = isForeign(r)
        ? `<span class="foreign-note" id="run-foreign">table ${esc(r.table_name)} · read-only here</span>`
        : `<span class="muted">table ${esc(r.table_name || fleet.own || "")}</span>`;
      const thr = spec?.spec?.acceptance?.accel_error_rms_m_s2;
      const info = [["spec", spec ? `<a href="#/specs">${esc(spec.name)}</a> #${r.spec_id}` : r.spec_id],
        ["identification", r.identification_id ? `<a href="#/identifications/${r.identification_id}">${r.identification_id}</a>` : "–"],
        ["level", `${fmt(r.level_db, 1)} dB`], ["created", `${when(r.created_at)} by ${esc(r.created_by)}`],
        ["started", when(r.started_at)], ["finished", when(r.finished_at)],
        ["abort", r.abort_reason ? `${esc(r.abort_reason)}: ${esc(r.abort_detail || "")} at ${fmt(r.abort_time_s)} s` : "–"]];
      $("run-info").innerHTML = info.map(([k, v]) => `<dt>${k}</dt><dd>${v}</dd>`).join("");
      const mm = [["RMS error", `${fmt(m.accel_error_rms_m_s2, 4)} m/s²`], ["acceptance", `${thr === undefined ? "no criterion" : fmt(thr) + " m/s²"} ${verdictPill(r)} <span class="muted" id="run-verdict-why">${esc(((m.acceptance || {}).reasons || []).join("; "))}</span>`],
        ["relative RMS error", fmt(m.accel_error_rms_rel, 4)], ["peak error", `${fmt(m.accel_error_peak_m_s2)} m/s²`],
        ["peak accel", `${fmt(m.peak_accel_m_s2)} m/s² (ref ${fmt(m.reference_peak_accel_m_s2)})`],
        ["peak velocity", `${fmt(m.peak_velocity_m_s)} m/s`], ["peak displacement", `${fmt(m.peak_displacement_m === undefined ? null : 1e3 * m.peak_displacement_m, 2)} mm`],
        ["duration", `${fmt(m.duration_s, 2)} s`]];
      $("run-metrics").innerHTML = mm.map(([k, v]) => `<dt>${k}</dt><dd>${v}</dd>`).join("");
      $("run-bands").querySelector("tbody").innerHTML = (m.band_rms_error_m_s2 || []).map((b) =>
        `<tr><td>${b.band_hz.map((x) => fmt(x, 0)).join("–")}</td><td class="num">${fmt(b.rms_m_s2, 4)}</td></tr>`).join("");
      if (["queued", "running"].includes(r.status)) {
        $("run-plot-note").innerHTML = `run in progress — follow it on the <a href="#/live">live view</a>`;
        if (!timer) timer = setInterval(() => { if (!stopped) load(); }, 1000);
        return;
      }
      clearInterval(timer); timer = null;
      if (r.signals_deleted_at) {
        $("run-plot-note").textContent = `signals deleted at ${when(r.signals_deleted_at)} (retention); the metrics remain`;
        return;
      }
      if (!plots.length) await drawSignals(r, thr);
    } catch (e) { $("run-error").textContent = e.message; }
  }

  async function drawSignals(r, thr) {
    const expected = ((r.metrics || {}).duration_s || 20) / 1e-4;
    const decimate = Math.max(1, Math.ceil(expected / 20000));
    const sig = await get(`/api/v1/runs/${id}/signals?names=aref,a,err,x,u,dp&decimate=${decimate}&format=json`);
    const s = sig.signals;
    const n = (s.a || []).length;
    if (!s.err && s.a && s.aref) s.err = s.aref.map((v, k) => v - s.a[k]); // err = aref − a
    const t = Array.from({ length: n }, (_, k) => k * sig.dt_s);
    const box = $("run-plots");
    box.innerHTML = `<div class="muted">archived signals, ${n} samples at ${fmt(1 / sig.dt_s, 0)} Hz (decimate ${decimate})</div>`;
    const add = (title, series, data, o) => {
      const h = document.createElement("div"); h.className = "plot-title"; h.textContent = title; box.append(h);
      const el = document.createElement("div"); el.className = "plot"; box.append(el);
      plots.push(linePlot(el, series, data, { xLabel: "t (s)", sync: "run", ...o }));
    };
    add("acceleration: reference vs measured", [{ label: "a_ref", stroke: COLORS.ref, width: 3 }, { label: "a", stroke: COLORS.meas, width: 1 }], [t, s.aref, s.a], { yLabel: "m/s²" });
    const series = [{ label: "error", stroke: COLORS.err }];
    const data = [t, s.err];
    if (thr !== undefined) {
      // running RMS over 0.5 s next to the acceptance threshold
      const w = Math.max(1, Math.round(0.5 / sig.dt_s));
      let acc = 0; const rr = new Array(n);
      for (let k = 0; k < n; k++) { acc += s.err[k] ** 2; if (k >= w) acc -= s.err[k - w] ** 2; rr[k] = Math.sqrt(Math.max(acc, 0) / Math.min(k + 1, w)); }
      series.push({ label: "RMS 0.5 s", stroke: COLORS.rms }, { label: "acceptance", stroke: COLORS.thr, dash: [6, 4] });
      data.push(rr, t.map(() => thr));
    }
    add("error a_ref − a", series, data, { yLabel: "m/s²", height: 180 });
    add("displacement", [{ label: "x (mm)", stroke: COLORS.x }], [t, s.x.map((v) => 1e3 * v)], { yLabel: "mm", height: 160 });
    add("servovalve command", [{ label: "u (V)", stroke: COLORS.u }], [t, s.u], { yLabel: "V", height: 160 });
    add("force derivative", [{ label: "dp (N/s)", stroke: COLORS.dp }], [t, s.dp], { yLabel: "N/s", height: 160 });
  }

  $("run-abort").onclick = async () => {
    try { await post(`/api/v1/runs/${id}/abort`); load(); } catch (e) { $("run-error").textContent = e.message; }
  };
  load();
  return () => { stopped = true; clearInterval(timer); plots.forEach(destroy); };
}
