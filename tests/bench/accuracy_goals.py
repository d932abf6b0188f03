#!/usr/bin/python3
"""Issue 19's goals through the real service: for each seed an identification with the server's
defaults (noise on), then the paper's random reference, a 1-80 Hz sweep record at 10 m/s^2
with its own 0.5 s tapers, and optionally El Centro / Rinaldi conditioned, each with the
default controller (noise on); the error against the simulator's TRUE table acceleration
(accel_error_rms_true_m_s2) and the measured one. A run the feasibility prediction refuses at
0 dB is retried at -0.5 dB (the sweep: valve past 10 V near 6.8 Hz), and says so.

Starts its own server (fast pace, temporary data dir) from --bin; --config JSON merges into the
server's configuration (e.g. '{"identification": {"amplitude_v": 0.04}}'), --ident JSON into
every identification request, so a candidate default can be measured before it is one.

    /usr/bin/python3 tests/bench/accuracy_goals.py [--bin build/server/shakelab]
        [--seeds 1,2,3,4,5] [--cases paper,sweep,elcentro,rinaldi] [--estimator hv]
        [--config JSON] [--ident JSON]

Prints one line per run and a summary per case; not a test (a minute or more per seed).
"""

import argparse
import json
import math
import os
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve()
sys.path.insert(0, str(HERE.parents[1] / "integration"))
from conftest import Server  # noqa: E402

DATA = HERE.parents[1] / "data"
GOALS = {"paper": 0.012, "sweep": 0.02}


def sweep_record(dt=1e-4, duration=20.0):
    """1-80 Hz logarithmic sweep, 10 m/s^2 above 3 Hz (quadratic below), 0.5 s cosine tapers:
    the robustness table's sweep as a user's record that already rests at both ends."""
    n = int(round(duration / dt))
    r = math.log(80.0)
    a = []
    for i in range(n):
        t = i * dt
        phi = 2 * math.pi * duration / r * (math.exp(r * t / duration) - 1.0)
        e = min(t, duration - t)
        w = 1.0 if e >= 0.5 else 0.5 * (1 - math.cos(math.pi * max(e, 0.0) / 0.5))
        f = 80.0 ** (t / duration)
        a.append(10.0 * min(1.0, (f / 3.0) ** 2) * w * math.sin(phi))
    return {"kind": "record", "dt_s": dt, "accel_m_s2": a}


def specs():
    out = {
        "paper": {"name": "paper random, defaults",
                  "reference": {"kind": "random", "band_hz": [1, 80], "duration_s": 20,
                                "peak_accel_m_s2": 25, "seed": 1, "window": "hann"},
                  "controller": {"kind": "fl_tvc"}},
        "sweep": {"name": "sweep 1-80 Hz, 10 m/s^2, own tapers", "reference": sweep_record(),
                  "controller": {"kind": "fl_tvc"}},
    }
    for key, name in (("elcentro", "elcentro-1940-ns.at2"),
                      ("rinaldi", "northridge-1994-rinaldi-228.at2")):
        out[key] = {"name": f"{key} conditioned",
                    "reference": {"kind": "record", "format": "at2",
                                  "text": (DATA / name).read_text(), "scale": 1.0,
                                  "conditioning": {"mode": "auto"}},
                    "controller": {"kind": "fl_tvc"}}
    return out


def merge(a, b):
    for k, v in b.items():
        a[k] = merge(a.get(k, {}), v) if isinstance(v, dict) and isinstance(a.get(k), dict) else v
    return a


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--bin", default=str(HERE.parents[2] / "build" / "server" / "shakelab"))
    p.add_argument("--seeds", default="1,2,3,4,5")
    p.add_argument("--cases", default="paper,sweep")
    p.add_argument("--estimator", default=None, help="h1 | hv (default: the server's)")
    p.add_argument("--config", default="{}")
    p.add_argument("--ident", default="{}")
    args = p.parse_args()
    os.environ["SHAKELAB_BIN"] = args.bin
    seeds = [int(s) for s in args.seeds.split(",")]
    cases = args.cases.split(",")
    all_specs = specs()
    results = {c: [] for c in cases}
    with tempfile.TemporaryDirectory(prefix="accuracy-goals-") as tmp:
        s = Server(Path(tmp), config=json.loads(args.config) or None).start(timeout_s=60)
        try:
            ids = {}
            for c in cases:
                r = s.post("/api/v1/specs", all_specs[c], role="operator")
                assert r.status_code == 201, r.text
                ids[c] = r.json()["id"]
            for seed in seeds:
                body = merge({"simulation": {"noise": True, "seed": seed}, "seed": seed},
                             json.loads(args.ident))
                if args.estimator:
                    body["estimator"] = args.estimator
                r = s.post("/api/v1/identifications", body, role="operator")
                assert r.status_code == 202, r.text
                ident = s.wait_status(f"/api/v1/identifications/{r.json()['id']}",
                                      ("completed", "aborted", "failed"), timeout_s=1800)
                assert ident["status"] == "completed", ident
                a = s.post(f"/api/v1/identifications/{ident['id']}/approve", role="engineer")
                assert a.status_code == 200, a.text
                q = ident["quality"]
                bands = " ".join(f"{b['band_hz'][0]:g}-{b['band_hz'][1]:g}:{b['mean_coherence']:.3f}"
                                 for b in q["bands"])
                print(f"seed {seed}: identification {q['estimator']} (kappa {q['hv_kappa']:.3g}), "
                      f"excitation {q.get('excitation', {})}, coherence {bands}", flush=True)
                for c in cases:
                    level = 0.0
                    sim = {"noise": True, "seed": seed}
                    r = s.post("/api/v1/runs", {"spec_id": ids[c], "simulation": sim},
                               role="operator")
                    if r.status_code == 422:
                        level = -0.5
                        r = s.post("/api/v1/runs", {"spec_id": ids[c], "level_db": level,
                                                    "simulation": sim}, role="operator")
                    assert r.status_code == 202, r.text
                    run = s.wait_status(f"/api/v1/runs/{r.json()['id']}",
                                        ("completed", "aborted", "failed"), timeout_s=1800)
                    m = run["metrics"]
                    true = m.get("accel_error_rms_true_m_s2")
                    results[c].append(true)
                    print(f"  {c:8s} {run['status']} at {level:g} dB: true {true:.5f}, measured "
                          f"{m['accel_error_rms_m_s2']:.5f}, given (true) "
                          f"{m.get('accel_error_rms_given_true_m_s2')}", flush=True)
        finally:
            s.stop()
    print("summary (true acceleration, m/s^2):")
    for c in cases:
        v = results[c]
        goal = GOALS.get(c)
        verdict = "" if goal is None else (
            f" goal <= {goal}: {'met on every seed' if max(v) <= goal else 'NOT met'}")
        print(f"  {c:8s} " + " / ".join(f"{x:.4f}" for x in v) +
              f"  (mean {sum(v) / len(v):.4f}, max {max(v):.4f}){verdict}")


if __name__ == "__main__":
    main()
