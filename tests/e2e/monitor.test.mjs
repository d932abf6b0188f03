// Browser test of the web monitor (issue 7): Debian chromium (headless) driven by playwright-core.
//
//   node tests/e2e/monitor.test.mjs            (from the repository root)
//
// Starts the real server (SHAKELAB_BIN, default build/server/shakelab) in fast mode on a free port
// with a temporary data dir, prepares an approved identification and a short spec through the
// API, opens the monitor, signs in with the engineer token, starts a realtime run through the API
// and asserts that live frames arrive and the plots draw, then that the run appears in the runs
// list with its RMS error, that the run page plots its archived signals, and that the Approve
// button is shown to an engineer token and not to a viewer token. Screenshots go to
// build/test-artifacts/ (or SHAKELAB_ARTIFACTS). Exit status 0 on success.
import { spawn, execFileSync } from "node:child_process";
import { mkdtempSync, mkdirSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { ROOT, BIN, ART, loadChromium, launchOptions, check, until, freePort, apiOf, serve,
  engineerToken, stopAll } from "./harness.mjs";

const chromium = await loadChromium();
const FAKE = process.env.SHAKELAB_FAKE_SERVER === "1";

const dataDir = mkdtempSync(join(tmpdir(), "shakelab-e2e-"));
const profile = mkdtempSync(join(tmpdir(), "shakelab-e2e-chromium-"));
mkdirSync(ART, { recursive: true });
let server, other, context;
const port = await freePort();
const base = `http://127.0.0.1:${port}`;
const otherPort = await freePort();
const otherBase = `http://127.0.0.1:${otherPort}`;

const { api, waitJob } = apiOf(base);

let failed = false;
try {
  // ---- server
  const cfg = join(dataDir, "config.json");
  writeFileSync(cfg, JSON.stringify({ server: { allowed_origins: [base, `http://localhost:${port}`] } }));
  const log = [];
  if (FAKE) {
    server = spawn("/usr/bin/python3", [join(ROOT, "clients/python/tests/fake_server.py"), "--port", String(port),
      "--data-dir", dataDir, "--static", join(ROOT, "clients/web")], { stdio: ["ignore", "pipe", "pipe"] });
  } else {
    // A fleet of two tables on one (SQLite) archive: "bay-2" starts first and makes the
    // archive's engineer token, "bay-1" is the monitor's server.
    other = serve(["--config", cfg, "--port", String(otherPort), "--data-dir", dataDir, "--table-name", "bay-2"], log);
    await until("bay-2 health", async () => (await fetch(`${otherBase}/api/v1/health`)).ok, 30_000);
    server = serve(["--config", cfg, "--port", String(port), "--data-dir", dataDir, "--table-name", "bay-1"], log);
  }
  if (FAKE) {
    server.stdout.on("data", (d) => log.push(String(d)));
    server.stderr.on("data", (d) => log.push(String(d)));
  }
  server.on("exit", (code) => { if (code !== null && code !== 0) console.error(`server exited ${code}\n${log.join("")}`); });
  await until("server health", async () => (await fetch(`${base}/api/v1/health`)).ok, 30_000);
  const token = await engineerToken(dataDir);
  check(true, `server up at ${base}`);

  // ---- prerequisites through the API: an approved identification and a short spec
  const ident = await api("POST", "/api/v1/identifications", { blocks: 2, block_duration_s: 4, band_hz: [0.5, 100],
    simulation: { noise: false, seed: 1 } }, token);
  check((await waitJob("identifications", ident.id, token)).status === "completed", `identification ${ident.id} completed`);
  await api("POST", `/api/v1/identifications/${ident.id}/approve`, {}, token);
  const spec = await api("POST", "/api/v1/specs", {
    name: "e2e-random", reference: { kind: "random", band_hz: [1, 80], duration_s: 4, peak_accel_m_s2: 10, seed: 2, window: "hann" },
    controller: { kind: "fl_tvc", tvc_gains: { kd: 3, kv: 2, ka: 1 } },
    acceptance: { accel_error_rms_m_s2: 0.5, abort_accel_error_rms_m_s2: 3.0 }, level_db: 0 }, token);
  // a second, unapproved identification for the Approve-button check
  const ident2 = await api("POST", "/api/v1/identifications", { blocks: 2, block_duration_s: 2, band_hz: [1, 100] }, token);
  await waitJob("identifications", ident2.id, token);

  // ---- the other table's records (same archive, same token): an approved identification, a
  // spec and a run, and an unapproved identification
  let foreign = null;
  if (!FAKE) {
    const oi = await api("POST", "/api/v1/identifications", { blocks: 2, block_duration_s: 2, band_hz: [1, 100],
      simulation: { noise: false, seed: 3 } }, token, otherBase);
    await waitJob("identifications", oi.id, token, 120_000, otherBase);
    await api("POST", `/api/v1/identifications/${oi.id}/approve`, {}, token, otherBase);
    const os = await api("POST", "/api/v1/specs", { name: "bay-2-random", reference: { kind: "random", band_hz: [1, 40],
      duration_s: 2, peak_accel_m_s2: 5, seed: 4, window: "hann" }, controller: { kind: "fl_tvc", tvc_gains: { kd: 3, kv: 2, ka: 1 } },
      acceptance: { accel_error_rms_m_s2: 1.0 }, level_db: 0 }, token, otherBase);
    const or = await api("POST", "/api/v1/runs", { spec_id: os.id, simulation: { noise: false, seed: 5 } }, token, otherBase);
    await waitJob("runs", or.id, token, 120_000, otherBase);
    const oi2 = await api("POST", "/api/v1/identifications", { blocks: 2, block_duration_s: 2, band_hz: [1, 100] }, token, otherBase);
    await waitJob("identifications", oi2.id, token, 120_000, otherBase);
    foreign = { ident: oi2.id, spec: os.id, run: or.id };
    const tables = await api("GET", "/api/v1/tables", null, token);
    check(tables.this_table === "bay-1" && tables.items.map((t) => t.name).join(",") === "bay-1,bay-2",
      `GET /api/v1/tables lists the fleet: ${tables.items.map((t) => `${t.name} (${t.runs} runs)`).join(", ")}`);
  }

  // ---- browser
  context = await chromium.launchPersistentContext(profile, launchOptions);
  const page = context.pages()[0] || (await context.newPage());
  const pageErrors = [];
  page.on("pageerror", (e) => pageErrors.push(String(e)));
  // the deliberate bad-token attempt logs a failed 401 resource load: not a page error
  page.on("console", (m) => { if (m.type() === "error" && !m.text().startsWith("Failed to load resource")) pageErrors.push(`console: ${m.text()}`); });
  await page.goto(base + "/", { waitUntil: "load" });
  await page.waitForSelector("#token-input", { state: "visible", timeout: 15_000 });
  check(await page.isHidden("#main"), "monitor asks for a token first");
  await page.fill("#token-input", "wrong-token");
  await page.click("#token-submit");
  await page.waitForFunction(() => document.getElementById("login-error").textContent.length > 0, null, { timeout: 10_000 });
  check(true, `a bad token is refused: "${await page.textContent("#login-error")}"`);
  await page.fill("#token-input", token);
  await page.click("#token-submit");
  await page.waitForSelector("#who-role", { timeout: 10_000 });
  check((await page.textContent("#who-role")) === "engineer", "signed in as engineer");
  if (!FAKE) check((await page.textContent("#table-name")) === "table bay-1", "header shows this server's table name");
  check((await page.evaluate(() => sessionStorage.getItem("shakelab.token"))) === token, "token kept in sessionStorage");
  await page.waitForFunction(() => window.__shakelab.live.connected, null, { timeout: 15_000 });
  check(true, "telemetry WebSocket connected");

  // ---- a run started through the API: live frames arrive, the plots draw
  const before = await page.evaluate(() => ({ ...window.__shakelab.live }));
  const run = await api("POST", "/api/v1/runs", { spec_id: spec.id, pace: "realtime" }, token);
  await page.waitForFunction((id) => {
    const l = window.__shakelab.live;
    return l.lastFrame && l.lastFrame.job && l.lastFrame.job.id === id && l.pointsDrawn > 50 && l.draws > 3;
  }, run.id, { timeout: 30_000, polling: 100 });
  const live = await page.evaluate(() => ({ ...window.__shakelab.live, events: window.__shakelab.live.events.length }));
  check(live.frames - before.frames >= 5, `live frames arrive (${live.frames - before.frames} frames, ${live.samples} samples)`);
  const colours = await page.evaluate(() => {
    // count pixels of the two series colours on the acceleration plot's canvas
    const c = document.querySelector("#plot-acc canvas");
    const d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    const near = (i, r, g, b) => Math.abs(d[i] - r) + Math.abs(d[i + 1] - g) + Math.abs(d[i + 2] - b) < 60 && d[i + 3] > 100;
    let ref = 0, meas = 0;
    for (let i = 0; i < d.length; i += 4) { if (near(i, 96, 165, 250)) ref++; if (near(i, 249, 115, 22)) meas++; }
    return { ref, meas, w: c.width, h: c.height };
  });
  check(colours.ref > 200 && colours.meas > 200,
    `acceleration plot draws reference and measured lines (${colours.ref} and ${colours.meas} px on ${colours.w}x${colours.h})`);
  await page.waitForFunction(() => document.getElementById("live-rms").textContent !== "–", null, { timeout: 10_000 });
  check(true, `running RMS error shown: ${await page.textContent("#live-rms")} m/s², ${await page.textContent("#live-thr")}`);
  await page.screenshot({ path: join(ART, "monitor-live.png"), fullPage: true });
  check(true, `screenshot ${join(ART, "monitor-live.png")}`);

  const done = await waitJob("runs", run.id, token);
  check(done.status === "completed", `run ${run.id} completed (RMS error ${done.metrics.accel_error_rms_m_s2} m/s²)`);
  await page.waitForFunction((id) => window.__shakelab.live.events.some((e) => e.event === "job_finished" && e.job && e.job.id === id),
    run.id, { timeout: 10_000 });
  check(true, "job_finished event shown in the events list");

  // ---- the runs list shows the run with its RMS error
  await page.goto(base + "/#/runs");
  const cell = await page.waitForSelector(`tr[data-run-id="${run.id}"] td.rms`, { timeout: 10_000 });
  const shown = Number(await cell.getAttribute("data-rms"));
  const text = (await cell.textContent()).trim();
  const want = done.metrics.accel_error_rms_m_s2;
  check(Math.abs(shown - want) <= 1e-12 * Math.max(1, Math.abs(want)) && Math.abs(Number(text) - want) <= 0.5e-4 + 1e-9 * want,
    `run ${run.id} listed with RMS error ${text} m/s² (API ${want})`);
  await page.screenshot({ path: join(ART, "monitor-runs.png"), fullPage: true });

  // ---- the fleet: this table by default, all tables, one other table; its records read-only
  if (foreign) {
    const listed = async () => page.$$eval("#runs-table tbody tr[data-run-id]", (rows) =>
      rows.map((r) => ({ id: Number(r.dataset.runId), table: r.querySelector("td.col-table").textContent,
        foreign: r.querySelector("td.col-table").classList.contains("foreign"), shown: getComputedStyle(r.querySelector("td.col-table")).display !== "none" })));
    await page.waitForSelector(`#runs-table-select option[value="bay-2"]`, { state: "attached", timeout: 10_000 });
    let rows = await listed();
    check(rows.every((r) => r.table === "bay-1" && !r.shown), `this table's runs only by default (${rows.length} rows, table column hidden)`);
    await page.selectOption("#runs-table-select", "*");
    await page.waitForSelector(`tr[data-run-id="${foreign.run}"]`, { timeout: 10_000 });
    rows = await listed();
    check(rows.some((r) => r.table === "bay-2" && r.foreign && r.shown) && rows.some((r) => r.table === "bay-1" && !r.foreign),
      `all tables: ${rows.map((r) => `${r.id}@${r.table}`).join(" ")}, the other table's marked`);
    await page.selectOption("#runs-table-select", "bay-2");
    await page.waitForFunction(() => [...document.querySelectorAll("#runs-table tbody tr[data-run-id]")].every((r) =>
      r.querySelector("td.col-table").textContent === "bay-2"), null, { timeout: 10_000 });
    check(true, "one other table's runs");
    await page.screenshot({ path: join(ART, "monitor-fleet-runs.png"), fullPage: true });
    await page.goto(base + `/#/runs/${foreign.run}`);
    await page.waitForSelector("#run-foreign", { timeout: 10_000 });
    await page.waitForFunction(() => document.querySelectorAll("#run-plots .uplot").length >= 5, null, { timeout: 20_000 });
    check((await page.textContent("#run-foreign")).includes("bay-2"), "another table's run opens read-only, with its signals");
    await page.goto(base + "/#/specs");
    await page.waitForSelector(`tr[data-spec-id="${foreign.spec}"]`, { timeout: 10_000 });
    const ownSpecShown = !!(await page.$(`tr[data-spec-id="${spec.id}"]`));
    const foreignRunButton = !!(await page.$(`tr[data-spec-id="${foreign.spec}"] button[data-run]`));
    check(!ownSpecShown && !foreignRunButton,
      "specs: the table chosen on the runs page is kept (bay-2 only), its spec without a Run button");
    await page.selectOption("#specs-table-select", "*");
    await page.waitForSelector(`tr[data-spec-id="${spec.id}"] button[data-run]`, { timeout: 10_000 });
    check(!(await page.$(`tr[data-spec-id="${foreign.spec}"] button[data-run]`)), "all tables' specs: Run only on this table's");
    await page.goto(base + `/#/identifications/${foreign.ident}`);
    await page.waitForSelector("#id-foreign", { timeout: 10_000 });
    await page.waitForFunction(() => document.querySelectorAll("#id-plots .uplot").length >= 7, null, { timeout: 20_000 });
    check(await page.isHidden("#id-approve"), "another table's completed identification: spectra drawn, no Approve for the engineer");
    await page.screenshot({ path: join(ART, "monitor-fleet-identification.png"), fullPage: true });
    await page.goto(base + "/#/runs");
    await page.selectOption("#runs-table-select", "");
    await page.waitForFunction(() => [...document.querySelectorAll("#runs-table tbody tr[data-run-id]")].every((r) =>
      r.querySelector("td.col-table").textContent === "bay-1"), null, { timeout: 10_000 });
    check(true, "back to this table's runs");
  }

  // ---- an interlock trip as it happens: event, fault card, reset by an operator (or engineer)
  const tripSpec = await api("POST", "/api/v1/specs", {
    name: "e2e-trip", reference: { kind: "random", band_hz: [1, 80], duration_s: 4, peak_accel_m_s2: 10, seed: 2, window: "hann" },
    controller: { kind: "fl_tvc", tvc_gains: { kd: 3, kv: 2, ka: 1 } },
    acceptance: { accel_error_rms_m_s2: 1e-5, abort_accel_error_rms_m_s2: 1e-4 }, level_db: 0 }, token);
  await page.goto(base + "/#/live");
  await page.waitForFunction(() => window.__shakelab.live.connected, null, { timeout: 15_000 });
  const tripRun = await api("POST", "/api/v1/runs", { spec_id: tripSpec.id, pace: "realtime" }, token);
  await page.waitForFunction((id) => window.__shakelab.live.events.some((e) => e.event === "interlock_trip" && e.job && e.job.id === id),
    tripRun.id, { timeout: 30_000 });
  const trip = await page.evaluate(() => window.__shakelab.live.events.find((e) => e.event === "interlock_trip"));
  check(trip.reason === "rms_error", `interlock trip shown as it happens (${trip.reason}: ${trip.detail})`);
  await page.waitForSelector("#live-fault:not([hidden])", { timeout: 10_000 });
  check(await page.isVisible(".events .trip"), "trip highlighted in the events list, fault card shown");
  await page.screenshot({ path: join(ART, "monitor-trip.png"), fullPage: true });
  const tripped = await waitJob("runs", tripRun.id, token);
  check(tripped.status === "aborted" && tripped.abort_reason === "rms_error", `run ${tripRun.id} aborted (rms_error)`);
  await page.click("#live-reset");
  await until("table idle after reset", async () => (await api("GET", "/api/v1/table", null, token)).state === "idle", 10_000);
  await page.waitForSelector("#live-fault", { state: "hidden", timeout: 10_000 });
  check(true, "Reset button clears the fault");

  // ---- run page: archived signals plotted
  await page.goto(base + `/#/runs/${run.id}`);
  await page.waitForFunction(() => document.querySelectorAll("#run-plots .uplot").length >= 5, null, { timeout: 20_000 });
  check(true, "run page plots its archived signals");
  await page.screenshot({ path: join(ART, "monitor-run.png"), fullPage: true });

  // ---- identification page: spectra, and Approve for an engineer only
  await page.goto(base + `/#/identifications/${ident2.id}`);
  await page.waitForFunction(() => document.querySelectorAll("#id-plots .uplot").length >= 7, null, { timeout: 20_000 });
  check(await page.isVisible("#id-approve"), "identification page: spectra drawn, Approve shown to the engineer");
  await page.screenshot({ path: join(ART, "monitor-identification.png"), fullPage: true });
  let viewer = null;
  if (FAKE) viewer = "viewer-token";
  else {
    const out = execFileSync(BIN, ["token", "create", "--role", "viewer", "--name", "e2e-viewer", "--data-dir", dataDir], { encoding: "utf8" });
    viewer = out.split("\n").map((l) => l.trim()).filter((l) => l && !l.includes(" ") && l.length >= 16).pop();
  }
  const vpage = await context.newPage();
  await vpage.goto(base + `/#/identifications/${ident2.id}`);
  await vpage.fill("#token-input", viewer);
  await vpage.click("#token-submit");
  await vpage.waitForSelector("#who-role", { timeout: 10_000 });
  check((await vpage.textContent("#who-role")) === "viewer", "second tab signed in as viewer");
  await vpage.waitForFunction(() => document.querySelectorAll("#id-plots .uplot").length >= 7, null, { timeout: 20_000 });
  check(await vpage.isHidden("#id-approve"), "Approve hidden from a viewer token");

  check(pageErrors.length === 0, `no page errors${pageErrors.length ? ": " + pageErrors.join(" | ") : ""}`);
  console.log("e2e monitor test passed");
} catch (e) {
  failed = true;
  console.error(`not ok - ${e.stack || e}`);
  try {
    const p = context && context.pages()[0];
    if (p) { await p.screenshot({ path: join(ART, "monitor-failure.png"), fullPage: true }); console.error(`failure screenshot in ${ART}`); }
  } catch { /* best effort */ }
} finally {
  if (context) await context.close().catch(() => {});
  await stopAll([server, other]);
  rmSync(profile, { recursive: true, force: true });
  if (!failed) rmSync(dataDir, { recursive: true, force: true });
  else console.error(`server data kept in ${dataDir}`);
}
process.exit(failed ? 1 : 0);
