// Specs list, with a Run button for operator tokens.
import { get, post, hasRole, fmt, esc, when } from "./api.js";
import { viewRoot, isForeign, tableQuery, tablePicker, tableCell } from "./api.js";

export function mountSpecs(main) {
  main = viewRoot(main); // a detached root stays valid for late async updates
  main.innerHTML = `<div class="card"><div class="row"><h2 style="margin:0">Test specifications</h2>
    <select id="specs-table-select" title="which tables' specifications"></select></div>
    <table id="specs-table"><thead><tr><th class="num">id</th><th class="col-table">table</th><th>name</th><th>reference</th><th>controller</th>
    <th class="num">level dB</th><th class="num">duration s</th><th class="num">peak m/s²</th><th class="num">acceptance m/s²</th>
    <th>created</th><th></th></tr></thead><tbody></tbody></table><p class="error" id="specs-error"></p></div>`;
  const $ = (i) => main.querySelector("#" + i);
  async function load() {
    try {
      const page = await get(`/api/v1/specs?limit=200&offset=0${tableQuery()}`);
      const canRun = hasRole("operator");
      $("specs-table").querySelector("tbody").innerHTML = (page.items || []).slice().sort((a, b) => b.id - a.id).map((s) => {
        const b = s.spec || {}, sum = s.reference_summary || {};
        return `<tr data-spec-id="${s.id}"><td class="num">${s.id}</td>${tableCell(s)}<td>${esc(s.name)}</td><td>${esc(b.reference?.kind)}</td>
          <td>${esc(b.controller?.kind)}</td><td class="num">${fmt(b.level_db, 1)}</td><td class="num">${fmt(sum.duration_s, 2)}</td>
          <td class="num">${fmt(sum.peak_accel_m_s2)}</td><td class="num">${fmt(b.acceptance?.accel_error_rms_m_s2)}</td>
          <td>${when(s.created_at)}</td><td>${canRun && !isForeign(s) ? `<button data-run="${s.id}">Run</button>` : ""}</td></tr>`;
      }).join("") || `<tr><td colspan="11" class="muted">no specs yet</td></tr>`;
    } catch (e) { $("specs-error").textContent = e.message; }
  }
  $("specs-table").onclick = async (ev) => {
    const b = ev.target.closest("button[data-run]");
    if (!b) return;
    // Starting a run moves the table: the operator confirms which spec (issue 12).
    const row = b.closest("tr");
    const name = row ? row.children[1].textContent : `#${b.dataset.run}`;
    if (!confirm(`Start a run of spec ${b.dataset.run} "${name}" on the table now?`)) return;
    try {
      const run = await post("/api/v1/runs", { spec_id: Number(b.dataset.run) });
      location.hash = `#/live`;
      console.info("started run", run.id);
    } catch (e) { $("specs-error").textContent = e.message; }
  };
  tablePicker($("specs-table-select"), $("specs-table"), load);
  load();
  return () => {};
}
