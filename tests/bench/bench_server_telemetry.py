#!/usr/bin/python3
"""Benchmark (not a test) of the service under load, issues 6 and 17: a realtime-paced run at
10 kHz, (a) with nothing else attached (the control, measured in the same invocation), (b) with
N WebSocket telemetry clients at 1 kHz (default 50, python3-websockets, spread over --procs
processes so that the readers keep up) and a REST load at a fixed rate (default 1,000 GET/s of
/api/v1/table, Debian's wrk with a Lua delay() pacing each connection, the delay corrected for
the request's own time by a short calibration against the same server). Each scenario runs on a
fresh server so the loop figures of GET /api/v1/table cover that run only. Prints the p99 REST
latency (wrk's latency distribution), the frames and dropped frames of every reading client,
and the loop's overruns and wake-up lateness in both scenarios. Issue 17's goals: p99 REST
< 5 ms, no dropped frame at any client, overruns no higher than the control's.

  /usr/bin/python3 tests/bench/bench_server_telemetry.py [--duration 60] [--clients 50]
      [--rest-rate 1000] [--wrk-connections 50] [--calibrate 3] [--procs 2]
      (SHAKELAB_BIN=... to choose the binary; --duration is each scenario's run length, s)

Pacing: wrk's delay() is the pause between a connection's response and its next request, so a
fixed connections/rate pause gives less than the rate (899 req/s of 1,000: each period is the
pause plus the request's own time). The script first runs wrk for --calibrate seconds at that
pause, takes the request's own time from the rate achieved (connections/rate_achieved - pause),
and runs the load with the pause less that time; the fractional part of the pause (delay() is
in whole milliseconds) is dithered. The achieved rate is printed next to the asked one.

On a 2-core machine the clients and wrk compete with the server for CPU; the script prints the
load average before and after so that a loaded run can be told apart.
"""

from __future__ import annotations

import argparse
import asyncio
import multiprocessing
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "telemetry"))
from conftest import RUN_SPEC, SMALL_IDENT, Server  # noqa: E402
from ws_helpers import Watcher  # noqa: E402


def prepare(duration_s: float) -> Server:
    s = Server(Path(tempfile.mkdtemp(prefix="shakelab-bench-")))
    ident = s.post("/api/v1/identifications", SMALL_IDENT)["id"]
    assert s.wait("identifications", ident)["status"] == "completed"
    s.post(f"/api/v1/identifications/{ident}/approve")
    spec = dict(RUN_SPEC, name="bench-60s")
    spec["reference"] = dict(RUN_SPEC["reference"], duration_s=duration_s)
    spec["acceptance"] = {"accel_error_rms_m_s2": 5.0, "abort_accel_error_rms_m_s2": 50.0}
    s.bench_spec = s.post("/api/v1/specs", spec)["id"]
    return s


WRK_LUA = """
wrk.headers["Authorization"] = "Bearer {token}"
local whole, frac = {whole_ms}, {frac}
function delay()
  if math.random() < frac then return whole + 1 end
  return whole
end
"""


def wrk_latency_ms(text: str, pct: str) -> float | None:
    """The pct line of wrk --latency's distribution ('99%   3.21ms'), in ms."""
    m = re.search(rf"^\s*{re.escape(pct)}\s+([\d.]+)(us|ms|s)\s*$", text, re.M)
    if not m:
        return None
    return float(m.group(1)) * {"us": 1e-3, "ms": 1.0, "s": 1e3}[m.group(2)]


def start_wrk(s: Server, pause_ms: float, connections: int, seconds: float, workdir: Path):
    """wrk with `connections` connections, each pausing pause_ms between a response and its
    next request (wrk's delay(), whole milliseconds dithered to the fraction asked)."""
    lua = workdir / "pace.lua"
    pause_ms = max(0.0, pause_ms)
    whole = int(pause_ms)
    lua.write_text(WRK_LUA.format(token=s.token, whole_ms=whole, frac=f"{pause_ms - whole:.4f}"))
    return subprocess.Popen(["wrk", "-t1", f"-c{connections}", f"-d{max(1, round(seconds))}s",
                             "--latency", "--timeout", "5s", "-s", str(lua),
                             s.url + "/api/v1/table"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def wrk_rate(text: str) -> float | None:
    m = re.search(r"^Requests/sec:\s+([\d.]+)", text, re.M)
    return float(m.group(1)) if m else None


def paced_pause_ms(s: Server, rate: float, connections: int, seconds: float,
                   workdir: Path) -> tuple[float, float | None]:
    """The pause that gives `rate` requests/s over `connections`: a connection's period is
    connections/rate, of which the request itself takes connections/achieved - pause at the
    uncorrected pause (measured for `seconds` against this server). Returns (pause, the
    calibration's achieved rate)."""
    period_ms = 1000.0 * connections / rate
    if seconds <= 0:
        return period_ms, None
    out = start_wrk(s, period_ms, connections, seconds, workdir).communicate(timeout=seconds + 60)[0]
    achieved = wrk_rate(out)
    if not achieved:
        return period_ms, None
    own_ms = max(0.0, 1000.0 * connections / achieved - period_ms)
    return period_ms - own_ms, achieved


def reader_process(ws_base: str, token: str, clients: int, ready, stop, out):
    """Runs `clients` Watchers in one asyncio loop; returns (frames, dropped) per client."""

    async def main():
        watchers = [Watcher(ws_base, token, 1000) for _ in range(clients)]
        stop_ev = asyncio.Event()
        tasks = [asyncio.create_task(w.run(stop_ev)) for w in watchers]
        await asyncio.gather(*(w.connected.wait() for w in watchers))
        ready.set()
        await asyncio.to_thread(stop.wait)
        stop_ev.set()
        await asyncio.gather(*tasks)
        return watchers

    watchers = asyncio.run(main())
    rows = []
    for w in watchers:
        frames = [m for _, m in w.parsed() if m.get("type") == "frame"]
        run_frames = [m for m in frames if isinstance(m.get("job"), dict)
                      and m["job"].get("type") == "run"]
        rows.append((len(run_frames), max((m.get("dropped", 0) for m in frames), default=0)))
    out.put(rows)


def scenario(duration_s: float, clients: int, rest_rate: float, procs: int,
             wrk_connections: int, calibrate_s: float) -> dict:
    s = prepare(duration_s)
    work = Path(tempfile.mkdtemp(prefix="shakelab-bench-wrk-"))
    try:
        pause_ms, calibration_rps = (paced_pause_ms(s, rest_rate, wrk_connections, calibrate_s, work)
                                     if rest_rate > 0 else (0.0, None))
        before = s.get("/api/v1/table")["loop"]
        ctx = multiprocessing.get_context("spawn")
        stop, out = ctx.Event(), ctx.Queue()
        readers = []
        per = [clients // procs + (1 if i < clients % procs else 0) for i in range(procs)]
        for n in (p for p in per if p > 0):
            ready = ctx.Event()
            pr = ctx.Process(target=reader_process,
                             args=(s.ws_base, s.token, n, ready, stop, out))
            pr.start()
            readers.append((pr, ready))
        for pr, ready in readers:
            if not ready.wait(60):
                raise RuntimeError("telemetry readers did not connect")
        t0 = time.monotonic()
        run_id = s.start_run(s.bench_spec, 1, "realtime")
        wrk = start_wrk(s, pause_ms, wrk_connections, duration_s, work) if rest_rate > 0 else None
        run = s.wait("runs", run_id, duration_s * 5 + 60)
        wall = time.monotonic() - t0
        wrk_out = wrk.communicate(timeout=duration_s + 60)[0] if wrk else ""
        time.sleep(0.5)
        stop.set()
        rows = [r for _ in readers for r in out.get(timeout=120)]
        for pr, _ in readers:
            pr.join(60)
        after = s.get("/api/v1/table")["loop"]
        return {"status": run["status"], "wall_s": wall, "run_s": run["metrics"]["duration_s"],
                "lateness_us": after["lateness_us"], "compute_us": after["compute_us"],
                "overruns": after["overruns"] - before["overruns"],
                "longest_overrun_burst": after["longest_overrun_burst"],
                "paced_cycles": after.get("paced_cycles"), "clients": rows,
                "rest_rps": wrk_rate(wrk_out), "rest_pause_ms": pause_ms,
                "rest_calibration_rps": calibration_rps,
                "rest_p50_ms": wrk_latency_ms(wrk_out, "50%"),
                "rest_p99_ms": wrk_latency_ms(wrk_out, "99%"),
                "rest_non2xx": re.findall(r"Non-2xx or 3xx responses: (\d+)", wrk_out),
                "wrk": wrk_out}
    finally:
        s.stop()
        shutil.rmtree(work, ignore_errors=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=60.0, help="run length, s (each scenario)")
    ap.add_argument("--clients", type=int, default=50, help="telemetry readers at 1 kHz")
    ap.add_argument("--rest-rate", type=float, default=1000.0, help="REST requests/s (wrk)")
    ap.add_argument("--wrk-connections", type=int, default=50,
                    help="wrk connections (more: a finer pause per connection)")
    ap.add_argument("--calibrate", type=float, default=3.0,
                    help="seconds of wrk that measure the request's own time (0: no correction)")
    ap.add_argument("--procs", type=int, default=2, help="processes the readers are spread over")
    a = ap.parse_args()
    if not shutil.which("wrk"):
        sys.exit("bench_server_telemetry: wrk is not installed (apt-get install wrk)")
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    results = []
    for name, c, rate in (("control: no clients", 0, 0.0),
                          (f"{a.clients} ws clients @1kHz + REST {a.rest_rate:g}/s", a.clients,
                           a.rest_rate)):
        r = scenario(a.duration, c, rate, max(1, a.procs), a.wrk_connections, a.calibrate)
        results.append(r)
        lat = r["lateness_us"]
        print(f"[{name}] {r['status']} run {r['run_s']:.1f} s in {r['wall_s']:.1f} s wall, "
              f"paced cycles {r['paced_cycles']}")
        print(f"  lateness us: p50 {lat['p50']:.1f}  p99 {lat['p99']:.1f}  p99.9 {lat['p999']:.1f}  "
              f"max {lat['max']:.1f}")
        cu = r["compute_us"]
        print(f"  compute  us: p50 {cu['p50']:.2f}  p99 {cu['p99']:.2f}  p99.9 {cu['p999']:.2f}  "
              f"max {cu['max']:.1f}")
        print(f"  overruns {r['overruns']}  longest burst {r['longest_overrun_burst']}")
        if rate > 0:
            print(f"  REST pacing: {a.wrk_connections} connections, pause {r['rest_pause_ms']:.2f} ms"
                  f" (uncorrected {1000.0 * a.wrk_connections / rate:.2f} ms gave "
                  f"{r['rest_calibration_rps']} req/s in calibration)")
            print(f"  REST: {r['rest_rps']} req/s achieved of {rate:g} asked, p50 {r['rest_p50_ms']} ms, "
                  f"p99 {r['rest_p99_ms']} ms, non-2xx {r['rest_non2xx'] or 0}")
        if c > 0:
            frames = [f for f, _ in r["clients"]]
            dropped = [d for _, d in r["clients"]]
            print(f"  {len(r['clients'])} readers: run frames per client min {min(frames)} max "
                  f"{max(frames)}; dropped per client {dropped}; clients with drops "
                  f"{sum(1 for d in dropped if d > 0)}")
        sys.stdout.flush()
    ctl, loaded = results
    print(f"overruns: {loaded['overruns']} with clients vs {ctl['overruns']} without "
          f"(goal: no higher); p99 REST {loaded['rest_p99_ms']} ms (goal < 5 ms); "
          f"max dropped {max((d for _, d in loaded['clients']), default=0)} (goal 0)")
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
