// Shared set-up of the browser tests (monitor.test.mjs, report.test.mjs): playwright-core from
// clients/web/node_modules driving Debian's chromium, the real server binary on a free loopback
// port, and small helpers. A missing chromium or playwright-core exits 77 (ctest: skipped).
import { spawn } from "node:child_process";
import { existsSync, readFileSync } from "node:fs";
import { join, resolve, dirname } from "node:path";
import { fileURLToPath } from "node:url";
import net from "node:net";

export const ROOT = resolve(dirname(fileURLToPath(import.meta.url)), "..", "..");
export const BIN = process.env.SHAKELAB_BIN || join(ROOT, "build/server/shakelab");
export const ART = process.env.SHAKELAB_ARTIFACTS || join(ROOT, "build/test-artifacts");
const PLAYWRIGHT = join(ROOT, "clients/web/node_modules/playwright-core/index.mjs");
const CHROMIUM = process.env.SHAKELAB_CHROMIUM || "/usr/bin/chromium";
const DEADLINE = Date.now() + 240_000;

/** playwright's chromium, or exit 77 when it or the browser is missing. */
export async function loadChromium() {
  for (const [what, path] of [["playwright-core (run scripts/setup: npm install in clients/web)", PLAYWRIGHT], ["chromium", CHROMIUM]]) {
    if (!existsSync(path)) { console.error(`skip: ${what} not found at ${path}`); process.exit(77); }
  }
  return (await import(PLAYWRIGHT)).chromium;
}

/** Launch options: headless Debian chromium with nothing of its own on the network. */
export const launchOptions = {
  executablePath: CHROMIUM, headless: true, viewport: { width: 1400, height: 1000 },
  args: ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-quic", "--no-first-run",
    "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage"],
};

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
export function check(cond, msg) { if (!cond) throw new Error(`assertion failed: ${msg}`); console.log(`ok - ${msg}`); }
export async function until(what, fn, timeoutMs = 30_000, everyMs = 100) {
  const end = Math.min(Date.now() + timeoutMs, DEADLINE);
  let last;
  while (Date.now() < end) {
    try { last = await fn(); if (last) return last; } catch (e) { last = e; }
    await sleep(everyMs);
  }
  throw new Error(`timed out waiting for ${what} (last: ${last instanceof Error ? last.message : JSON.stringify(last)})`);
}
export function freePort() {
  return new Promise((res, rej) => {
    const s = net.createServer();
    s.listen(0, "127.0.0.1", () => { const p = s.address().port; s.close(() => res(p)); });
    s.on("error", rej);
  });
}

/** JSON API calls against `base` with a bearer token: api(method, path, body, token, at). */
export function apiOf(base) {
  async function api(method, path, body, token, at = base) {
    const res = await fetch(at + path, {
      method, headers: { Authorization: `Bearer ${token}`, ...(body ? { "Content-Type": "application/json" } : {}) },
      body: body ? JSON.stringify(body) : undefined,
    });
    const text = await res.text();
    if (!res.ok) throw new Error(`${method} ${path} -> ${res.status} ${text}`);
    return text ? JSON.parse(text) : null;
  }
  async function waitJob(kind, id, token, timeoutMs = 120_000, at = base) {
    const final = kind === "runs" ? ["completed", "aborted", "failed", "interrupted"] : ["completed", "failed", "interrupted"];
    return until(`${kind} ${id} to finish`, async () => {
      const j = await api("GET", `/api/v1/${kind}/${id}`, null, token, at);
      return final.includes(j.status) ? j : null;
    }, timeoutMs, 200);
  }
  return { api, waitJob };
}

/** `shakelab serve` (fast pace) with its output collected in `log`. */
export function serve(args, log) {
  if (!existsSync(BIN)) throw new Error(`server binary ${BIN} not found (build it, or set SHAKELAB_BIN)`);
  const p = spawn(BIN, ["serve", "--pace", "fast", ...args], { cwd: ROOT, stdio: ["ignore", "pipe", "pipe"] });
  p.stdout.on("data", (d) => log.push(String(d)));
  p.stderr.on("data", (d) => log.push(String(d)));
  return p;
}

/** The first engineer token the server wrote into its data dir. */
export function engineerToken(dataDir) {
  return until("engineer.token", () => {
    const f = join(dataDir, "engineer.token");
    return existsSync(f) && readFileSync(f, "utf8").trim().split("\n")[0];
  });
}

/** SIGTERM, then SIGKILL after 5 s, for each process still running. */
export async function stopAll(procs) {
  for (const p of procs) {
    if (p && p.exitCode === null) {
      p.kill("SIGTERM");
      await Promise.race([new Promise((r) => p.on("exit", r)), sleep(5000)]);
      if (p.exitCode === null) p.kill("SIGKILL");
    }
  }
}
