#!/usr/bin/python3
"""Benchmark (not a test), issue 6: loop wake-up lateness of a 60 s realtime-paced run at 10 kHz,
(a) with nothing else attached, (b) with 20 WebSocket clients at 1 kHz and an HTTP load (a
thread pool hammering GET /api/v1/table). Each scenario runs on a fresh server so the loop
figures of GET /api/v1/table cover that run only.

  SHAKELAB_BIN=build-telem/server/shakelab /usr/bin/python3 tests/bench/bench_server_telemetry.py [--duration 60]
"""

from __future__ import annotations

import argparse
import asyncio
import concurrent.futures
import sys
import tempfile
import threading
import time
from pathlib import Path

import requests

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


def scenario(duration_s: float, clients: int, http_threads: int) -> dict:
    s = prepare(duration_s)
    try:
        before = s.get("/api/v1/table")["loop"]
        stop_http = threading.Event()
        http_count = [0]

        def hammer():
            sess = requests.Session()
            sess.headers["Authorization"] = f"Bearer {s.token}"
            while not stop_http.is_set():
                r = sess.get(s.url + "/api/v1/table", timeout=10)
                r.raise_for_status()
                http_count[0] += 1

        pool = concurrent.futures.ThreadPoolExecutor(max(1, http_threads))
        futs = [pool.submit(hammer) for _ in range(http_threads)]
        watchers = [Watcher(s.ws_base, s.token, 1000) for _ in range(clients)]

        async def go():
            stop = asyncio.Event()
            tasks = [asyncio.create_task(w.run(stop)) for w in watchers]
            await asyncio.gather(*(w.connected.wait() for w in watchers))
            t0 = time.monotonic()
            run_id = await asyncio.to_thread(s.start_run, s.bench_spec, 1, "realtime")
            run = await asyncio.to_thread(s.wait, "runs", run_id, duration_s * 5 + 60)
            wall = time.monotonic() - t0
            await asyncio.sleep(0.5)
            stop.set()
            await asyncio.gather(*tasks)
            return run, wall

        run, wall = asyncio.run(go())
        stop_http.set()
        for f in futs:
            f.result()
        pool.shutdown()
        after = s.get("/api/v1/table")["loop"]
        frames = [len(w.job_frames("run", run["id"])) for w in watchers]
        dropped = [max((m.get("dropped", 0) for _, m in w.parsed() if m.get("type") == "frame"),
                       default=0) for w in watchers]
        return {"status": run["status"], "wall_s": wall, "run_s": run["metrics"]["duration_s"],
                "lateness_us": after["lateness_us"], "compute_us": after["compute_us"],
                "overruns": after["overruns"] - before["overruns"],
                "longest_overrun_burst": after["longest_overrun_burst"],
                "paced_cycles": after.get("paced_cycles"), "http_requests": http_count[0],
                "frames_per_client": (min(frames), max(frames)) if frames else None,
                "client_dropped_max": max(dropped) if dropped else None}
    finally:
        s.stop()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--clients", type=int, default=20)
    ap.add_argument("--http-threads", type=int, default=4)
    a = ap.parse_args()
    for name, c, h in (("idle", 0, 0), (f"{a.clients} ws clients @1kHz + http x{a.http_threads}",
                                        a.clients, a.http_threads)):
        r = scenario(a.duration, c, h)
        lat = r["lateness_us"]
        print(f"[{name}] {r['status']} run {r['run_s']:.1f} s in {r['wall_s']:.1f} s wall, "
              f"paced cycles {r['paced_cycles']}")
        print(f"  lateness us: p50 {lat['p50']:.1f}  p99 {lat['p99']:.1f}  p99.9 {lat['p999']:.1f}  "
              f"max {lat['max']:.1f}")
        cu = r["compute_us"]
        print(f"  compute  us: p50 {cu['p50']:.2f}  p99 {cu['p99']:.2f}  p99.9 {cu['p999']:.2f}  "
              f"max {cu['max']:.1f}")
        print(f"  overruns {r['overruns']}  longest burst {r['longest_overrun_burst']}  "
              f"http requests {r['http_requests']}  frames/client {r['frames_per_client']}  "
              f"max client dropped {r['client_dropped_max']}")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
