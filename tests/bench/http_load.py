#!/usr/bin/python3
"""HTTP benchmark of the lab service: requests/s and p50/p99 latency of GET /api/v1/runs/{id}
and GET /api/v1/table with N concurrent keep-alive clients, idle and during a realtime run.

Starts its own server (fast pace for the setup, the measured run realtime-paced) on a free port
with a temporary data dir, unless --url and --token point at a running one.

    /usr/bin/python3 tests/bench/http_load.py [--bin build/server/shakelab] [--clients 8]
                                              [--seconds 5]

Each client is a thread with its own http.client connection (keep-alive), so the figures are
the server's plus Python's client overhead; on a 2-core machine the loader competes with the
server for CPU, which makes the figures a lower bound of what the server can do.
"""

import argparse
import http.client
import json
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "integration"))
from conftest import SMALL_IDENT, Server, random_spec  # noqa: E402


def load(port, token, path, clients, seconds):
    lat = [[] for _ in range(clients)]
    errors = [0] * clients
    stop = time.monotonic() + seconds
    headers = {"Authorization": f"Bearer {token}"}

    def worker(i):
        c = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
        while time.monotonic() < stop:
            t0 = time.perf_counter()
            c.request("GET", path, headers=headers)
            r = c.getresponse()
            r.read()
            lat[i].append(time.perf_counter() - t0)
            if r.status != 200:
                errors[i] += 1
        c.close()

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(clients)]
    t0 = time.monotonic()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    wall = time.monotonic() - t0
    all_lat = sorted(x for l in lat for x in l)
    n = len(all_lat)
    q = statistics.quantiles(all_lat, n=100) if n >= 100 else [all_lat[-1]] * 99
    return {"requests": n, "rps": n / wall, "p50_ms": 1e3 * q[49], "p99_ms": 1e3 * q[98],
            "max_ms": 1e3 * all_lat[-1], "errors": sum(errors)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", help="shakelab binary (else $SHAKELAB_BIN or build/server/shakelab)")
    ap.add_argument("--clients", type=int, default=8)
    ap.add_argument("--seconds", type=float, default=5.0)
    a = ap.parse_args()
    if a.bin:
        import os
        os.environ["SHAKELAB_BIN"] = a.bin

    with tempfile.TemporaryDirectory() as d:
        s = Server(Path(d)).start()
        try:
            s.identify(SMALL_IDENT)
            spec = s.create_spec(random_spec(name="bench", duration_s=2.0))
            done = s.run(spec["id"])
            token = s.token("viewer")
            paths = [f"/api/v1/runs/{done['id']}", "/api/v1/table"]
            rows = []
            for p in paths:
                rows.append(("idle", p, load(s.port, token, p, a.clients, a.seconds)))
            long = s.create_spec(random_spec(name="bench-long",
                                             duration_s=len(paths) * a.seconds + 10))
            run = s.run(long["id"], wait=False, pace="realtime")
            s.wait_status(f"/api/v1/runs/{run['id']}", {"running"})
            for p in paths:
                rows.append(("realtime run", p, load(s.port, token, p, a.clients, a.seconds)))
            loop = s.get("/api/v1/table").json()["loop"]
            s.post(f"/api/v1/runs/{run['id']}/abort", role="operator")
            s.wait_status(f"/api/v1/runs/{run['id']}", {"aborted", "completed"})
        finally:
            s.stop()

    print(f"{a.clients} concurrent keep-alive clients, {a.seconds:g} s per case")
    print(f"{'table state':<14}{'path':<22}{'req/s':>9}{'p50 ms':>9}{'p99 ms':>9}"
          f"{'max ms':>9}{'errors':>8}")
    for state, p, r in rows:
        shown = "/api/v1/runs/{id}" if p.startswith("/api/v1/runs/") else p
        print(f"{state:<14}{shown:<22}{r['rps']:>9.0f}{r['p50_ms']:>9.2f}{r['p99_ms']:>9.2f}"
              f"{r['max_ms']:>9.2f}{r['errors']:>8}")
    print("loop during the loaded realtime run:", json.dumps(loop))


if __name__ == "__main__":
    main()
