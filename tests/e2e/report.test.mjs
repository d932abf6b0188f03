// Browser test of the run report (issue 15): GET /api/v1/runs/{id}/report opened in headless
// Debian chromium (playwright-core, tests/e2e/harness.mjs).
//
//   node tests/e2e/report.test.mjs            (from the repository root)
//
// Starts the real server in fast mode, makes an approved identification and a run of a spec
// whose name is markup and whose acceptance names a response spectrum and a PSD, then opens the
// run's report and asserts: the page made exactly one request (itself) and no other, no script
// ran (no dialog, no page error), every plot renders (an <svg class="plot"> with a non-zero box,
// each with plotted paths that have data and length), the TRS and PSD plots have their
// tolerance bands, the name shows as text, and the verdict is the run view's. The same for a
// run whose spec has no spectral criterion (its sections say so). A screenshot goes to
// build/test-artifacts/ (or SHAKELAB_ARTIFACTS). Exit status 0 on success.
import { mkdtempSync, mkdirSync, rmSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { ART, loadChromium, launchOptions, check, until, freePort, apiOf, serve, engineerToken, stopAll } from "./harness.mjs";

const chromium = await loadChromium();
const NAME = "<script>alert('report')</script><img src=\"http://198.51.100.1/x.png\"> & co";
const dataDir = mkdtempSync(join(tmpdir(), "shakelab-e2e-report-"));
mkdirSync(ART, { recursive: true });
const port = await freePort();
const base = `http://127.0.0.1:${port}`;
const { api, waitJob } = apiOf(base);
let server, browser;
let failed = false;

function spec(name, spectral) {
  const acceptance = { accel_error_rms_m_s2: 0.5, abort_accel_error_rms_m_s2: 5.0 };
  if (spectral) {
    acceptance.response_spectrum = { damping_ratio: 0.05, band_hz: [2, 30], lower_tolerance: -0.1, upper_tolerance: 0.3,
      required: "reference" };
    acceptance.psd = { band_hz: [2, 30], tolerance_db: 3, resolution_hz: 1 };
  }
  return { name, reference: { kind: "random", band_hz: [1, 40], duration_s: 4, peak_accel_m_s2: 5, seed: 3, window: "hann" },
    controller: { kind: "fl_tvc", tvc_gains: { kd: 1, kv: 0.5, ka: 0.25 } }, acceptance, level_db: 0 };
}

// Opens the report of `run` and checks what every report must hold; returns the plots' figures.
async function openReport(run, token, expectedPlots, screenshot) {
  const page = await browser.newPage();
  const requests = [], errors = [], dialogs = [];
  page.on("request", (r) => requests.push(r.url()));
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("console", (m) => { if (m.type() === "error") errors.push(`console: ${m.text()}`); });
  page.on("dialog", async (d) => { dialogs.push(d.message()); await d.dismiss(); });
  await page.setExtraHTTPHeaders({ Authorization: `Bearer ${token}` });
  const url = `${base}/api/v1/runs/${run.id}/report`;
  const res = await page.goto(url, { waitUntil: "networkidle" });
  check(res.status() === 200 && res.headers()["content-type"] === "text/html; charset=utf-8", `report of run ${run.id}: 200 text/html`);
  check(requests.length === 1 && requests[0] === url, `the page made no request but itself (${requests.length}: ${requests.join(", ")})`);
  check(errors.length === 0 && dialogs.length === 0, `no script ran, no page error (${errors.concat(dialogs).join(" | ")})`);
  const plots = await page.$$eval("svg.plot", (svgs) => svgs.map((s) => {
    const box = s.getBoundingClientRect();
    const paths = [...s.querySelectorAll("path.series")].map((p) => {
      const b = p.getBBox();
      return { points: Number(p.dataset.points), length: p.getTotalLength(), w: b.width, h: b.height };
    });
    return { id: s.id, w: box.width, h: box.height, paths, bands: s.querySelectorAll("path.band").length };
  }));
  check(JSON.stringify(plots.map((p) => p.id).sort()) === JSON.stringify([...expectedPlots].sort()),
    `plots ${plots.map((p) => p.id).join(", ")}`);
  for (const p of plots) {
    check(p.w > 100 && p.h > 100, `${p.id} renders ${p.w}x${p.h} px`);
    check(p.paths.length > 0 && p.paths.every((q) => q.points >= 2 && q.length > 50 && (q.w > 10 || q.h > 10)),
      `${p.id}: ${p.paths.length} plotted paths with data (${p.paths.map((q) => `${q.points} points, ${Math.round(q.length)} px`).join("; ")})`);
  }
  const word = await page.textContent("#verdict-word");
  const m = run.metrics;
  const expected = run.status !== "completed" ? "INCOMPLETE" : m.acceptance_passed === null ? "NO CRITERIA" : m.acceptance_passed ? "PASS" : "FAIL";
  check(word === expected, `the verdict is the run view's: ${word}`);
  const title = await page.textContent("h1");
  check(title.includes("run " + run.id), `title: ${title}`);
  if (screenshot) await page.screenshot({ path: join(ART, screenshot), fullPage: true });
  return { page, plots };
}

try {
  const log = [];
  server = serve(["--port", String(port), "--data-dir", dataDir], log);
  server.on("exit", (code) => { if (code !== null && code !== 0) console.error(`server exited ${code}\n${log.join("")}`); });
  await until("server health", async () => (await fetch(`${base}/api/v1/health`)).ok, 30_000);
  const token = await engineerToken(dataDir);
  const ident = await api("POST", "/api/v1/identifications", { blocks: 4, block_duration_s: 5, band_hz: [0.1, 100],
    simulation: { noise: false, seed: 1 } }, token);
  check((await waitJob("identifications", ident.id, token)).status === "completed", `identification ${ident.id} completed`);
  await api("POST", `/api/v1/identifications/${ident.id}/approve`, {}, token);
  browser = await chromium.launch(launchOptions);

  const s1 = await api("POST", "/api/v1/specs", spec(NAME, true), token);
  const r1 = await waitJob("runs", (await api("POST", "/api/v1/runs", { spec_id: s1.id, simulation: { noise: true, seed: 2 } }, token)).id, token);
  check(r1.status === "completed", `run ${r1.id} completed`);
  const { page, plots } = await openReport(r1, token, ["plot-accel", "plot-error-time", "plot-displacement", "plot-trs",
    "plot-psd", "plot-error"], "report-spectral.png");
  for (const id of ["plot-trs", "plot-psd"]) check(plots.find((p) => p.id === id).bands === 1, `${id} has its tolerance band`);
  const h1 = await page.textContent("h1");
  check(h1.includes(NAME), "the spec's name (markup) shows as text");
  check(await page.$$eval("script, img, link, iframe, object", (e) => e.length) === 0, "no script, img, link, iframe or object element");
  const text = await page.textContent("#conditions");
  check(/estimator (h1|h2|hv)/.test(text) && text.includes("noise true, seed 2"), "conditions name the estimator, noise and seed");

  const s2 = await api("POST", "/api/v1/specs", spec("no spectral criteria", false), token);
  const r2 = await waitJob("runs", (await api("POST", "/api/v1/runs", { spec_id: s2.id, simulation: { noise: false, seed: 1 } }, token)).id, token);
  const second = await openReport(r2, token, ["plot-accel", "plot-error-time", "plot-displacement", "plot-error"], "report-plain.png");
  check((await second.page.textContent("#trs")).includes("no response-spectrum criterion"), "the TRS section says the spec has none");
  console.log("e2e report test passed");
} catch (e) {
  failed = true;
  console.error(`not ok - ${e.stack || e}`);
} finally {
  if (browser) await browser.close().catch(() => {});
  await stopAll([server]);
  if (!failed) rmSync(dataDir, { recursive: true, force: true });
  else console.error(`server data kept in ${dataDir}`);
}
process.exit(failed ? 1 : 0);
