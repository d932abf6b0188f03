// Specs list, with a Run button for operator tokens.
import { get, post, hasRole, fmt, esc, when } from "./api.js";
import { viewRoot } from "./api.js";

export function mountSpecs(main) {
  main = viewRoot(main); // a detached root stays valid for late async updates
  main.innerHTML = `<div class="card"><h2>Test specifications</h2>
    <table id="specs-table"><thead><tr><th class="num">id</th><th>name</th><th>reference</th><th>controller</th>
    <th class="num">level dB</th><th class="num">duration s</th><th class="num">peak m/s²</th><th class="num">acceptance m/s²</th>
    <th>created</th><th></th></tr></thead><tbody></tbody></table><p class="error" id="specs-error"></p></div>`;
  const $ = (i) => main.querySelector("#" + i);
  async function load() {
    try {
      const page = await get("/api/v1/specs?limit=200&offset=0");
      const canRun = hasRole("operator");
      $("specs-table").querySelector("tbody").innerHTML = (page.items || []).slice().sort((a, b) => b.id - a.id).map((s) => {
        const b = s.spec || {}, sum = s.reference_summary || {};
        return `<tr><td class="num">${s.id}</td><td>${esc(s.name)}</td><td>${esc(b.reference?.kind)}</td>
          <td>${esc(b.controller?.kind)}</td><td class="num">${fmt(b.level_db, 1)}</td><td class="num">${fmt(sum.duration_s, 2)}</td>
          <td class="num">${fmt(sum.peak_accel_m_s2)}</td><td class="num">${fmt(b.acceptance?.accel_error_rms_m_s2)}</td>
          <td>${when(s.created_at)}</td><td>${canRun ? `<button data-run="${s.id}">Run</button>` : ""}</td></tr>`;
      }).join("") || `<tr><td colspan="10" class="muted">no specs yet</td></tr>`;
    } catch (e) { $("specs-error").textContent = e.message; }
  }
  $("specs-table").onclick = async (ev) => {
    const b = ev.target.closest("button[data-run]");
    if (!b) return;
    try {
      const run = await post("/api/v1/runs", { spec_id: Number(b.dataset.run) });
      location.hash = `#/live`;
      console.info("started run", run.id);
    } catch (e) { $("specs-error").textContent = e.message; }
  };
  load();
  return () => {};
}
