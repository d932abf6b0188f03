#!/usr/bin/python3
"""Seismic qualification run: real ground motions at full scale, signed off on their response spectra.

    clients/python/examples/earthquake.py                    # El Centro 1940 NS and Rinaldi 228
    clients/python/examples/earthquake.py --at2 my.at2 --noise
    clients/python/examples/earthquake.py --synthetic --pga-g 0.5

Each record goes to the server as PEER .AT2 text with ``"conditioning": {"mode": "auto"}``: the
server removes its baseline, high-passes it at the lowest corner that keeps it inside the table
(zero phase) and brings it to rest at both ends, and reports what that cost. The spec accepts on
the 5 %-damped response spectrum over 1-33 Hz within -10 %/+30 % of the record's own. Before the
run the script asks for the feasibility prediction (valve flow, force, command, pressures); the
run itself has two low-level pre-runs (-12 and -6 dB) that refine the drive, then one full-level
run. Uses the approved identification (or makes and approves one). Each run's test report (the
server's HTML page: conditions, verdict, time histories, TRS against RRS, error spectrum) is
saved as OUT/run-ID-report.html, the pre-runs' too, with the run's JSON as OUT/run-ID.json.
Exit status: 0 all passed; 3 a run failed its acceptance or did not complete; 1 an error.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

from shakelab import Client, ShakeLabError, ValidationError  # noqa: E402
from shakelab import at2  # noqa: E402
from shakelab.cli import ProgressBar  # noqa: E402
from shakelab.helpers import (ensure_identification, find_or_create_spec, run_verdict,  # noqa: E402
                              wait_table_idle)

DATA = Path(__file__).resolve().parents[3] / "tests" / "data"
# Gains for seismic records (README, Seismic tests): with the drive refined by pre-runs the TVC
# need not be stiff at high frequency, where it would pass the accelerometer's noise on.
SEISMIC_GAINS = {"kd": 2.0, "kv": 1.0, "ka": 0.05}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--url", default=os.environ.get("SHAKELAB_URL", "http://127.0.0.1:8080"))
    ap.add_argument("--token", default=None)
    ap.add_argument("--data-dir", default=None, help="server data dir holding engineer.token")
    ap.add_argument("--at2", action="append", help="PEER .AT2 file (repeatable; default both records in tests/data)")
    ap.add_argument("--synthetic", action="store_true", help="a synthetic record made here instead")
    ap.add_argument("--duration", type=float, default=20.0, help="synthetic record length, s")
    ap.add_argument("--pga-g", type=float, default=0.5, help="synthetic record peak, g")
    ap.add_argument("--seed", type=int, default=1, help="synthetic record / plant noise seed")
    ap.add_argument("--pre-runs", type=float, nargs="*", default=[-12.0, -6.0], help="pre-run levels, dB")
    ap.add_argument("--noise", action="store_true", help="simulated plant: sensor noise on")
    ap.add_argument("--blocks", type=int, help="identification blocks if one must be made")
    ap.add_argument("--block-duration", type=float, help="identification block length, s")
    ap.add_argument("--out", default="reports/earthquake", help="report directory (an HTML test report per run)")
    ap.add_argument("--timeout", type=float, default=3600)
    ap.add_argument("-q", "--quiet", action="store_true")
    a = ap.parse_args(argv)

    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    records = []
    if a.synthetic:
        acc = at2.synthetic(a.duration, 0.01, a.pga_g, a.seed)
        text = at2.format_at2(acc, 0.01, f"ShakeLab synthetic, {a.pga_g} g")
        (out / f"synthetic-s{a.seed}.at2").write_text(text)
        records.append((f"synthetic-s{a.seed}", text))
    else:
        for p in a.at2 or [DATA / "elcentro-1940-ns.at2", DATA / "northridge-1994-rinaldi-228.at2"]:
            records.append((Path(p).stem, Path(p).read_text()))

    c = Client(a.url, a.token, data_dir=a.data_dir)
    bar = None if a.quiet else ProgressBar()

    def cb(job, frac):
        if bar:
            bar.update(f"{job.kind} {job.id} {job.status:<9}", frac)
            if job.status in job.FINAL:
                bar.done()

    sim = {"noise": bool(a.noise), "seed": a.seed}
    worst = 0
    try:
        req = {k: v for k, v in (("blocks", a.blocks), ("block_duration_s", a.block_duration)) if v is not None}
        req["simulation"] = sim
        ident, _ = ensure_identification(c, req, timeout_s=a.timeout, progress=cb)
        for label, text in records:
            rec = at2.parse(text)
            body = {"name": f"eq {label} full scale, auto conditioning",
                    "reference": {"kind": "record", "format": "at2", "text": text, "scale": 1.0,
                                  "conditioning": {"mode": "auto"}},
                    "controller": {"kind": "fl_tvc", "variant": "improved", "tvc_gains": SEISMIC_GAINS},
                    "acceptance": {"response_spectrum": {"damping_ratio": 0.05, "band_hz": [1, 33],
                                                         "lower_tolerance": -0.10, "upper_tolerance": 0.30,
                                                         "required": "reference"}},
                    "level_db": 0}
            try:
                spec, created = find_or_create_spec(c, body)
            except ValidationError as e:
                print(f"{label}: the server refused the record: {e.detail}")
                worst = max(worst, 3)
                continue
            s = spec.get("reference_summary") or {}
            cond = s.get("conditioning") or {}
            print(f"{label}: PGA {rec.pga_m_s2 / at2.G_M_S2:.3f} g as recorded; conditioned with a "
                  f"{cond.get('highpass_hz', 0):.3f} Hz high-pass: peak {s.get('peak_displacement_m', 0):.4f} m, "
                  f"{s.get('peak_velocity_m_s', 0):.3f} m/s, {s.get('peak_accel_m_s2', 0):.3f} m/s² "
                  f"(rms change {100 * cond.get('rms_accel_change_rel', 0):+.1f} %, spectrum change above "
                  f"2x corner at most {100 * cond.get('spectrum_change_max_rel', 0):.1f} %)")
            try:
                p = c.prediction(spec.id, ident.id)
                q = p["quantities"]
                print(f"  prediction: feasible {p['feasible']} (limiting {p['limiting']}, largest level "
                      f"{p['max_feasible_level_db']:+.1f} dB); valve command {q['valve_command']['peak']:.2f} of "
                      f"{q['valve_command']['limit']:.0f} V, flow {1000 * q['flow']['peak']:.2f} l/s, "
                      f"force {q['force']['peak'] / 1000:.1f} of {q['force']['limit'] / 1000:.0f} kN; "
                      f"tracking error {100 * p['tracking_error']['rel']:.2f} % of the rms expected")
            except ShakeLabError as e:
                print(f"  prediction unavailable: {e}")
            wait_table_idle(c, a.timeout)
            try:
                run = c.start_run(spec.id, ident.id, simulation=sim, pre_runs=a.pre_runs)
            except ValidationError as e:
                print(f"  run refused: {e.detail}")
                worst = max(worst, 3)
                continue
            run = c.wait(run, a.timeout, progress=cb)
            m = run.get("metrics") or {}
            rs = m.get("response_spectrum") or {}
            verdict = run_verdict(run)[0] or "NO CRITERIA"
            true, measured = m.get("accel_error_rms_true_m_s2"), m.get("accel_error_rms_m_s2")
            ref_rms = s.get("rms_accel_m_s2") or 0
            err = (f"rms error {true:.4f} m/s² against the true acceleration "
                   f"({100 * true / ref_rms:.2f} % of the rms), {measured:.4f} measured"
                   if true is not None and measured is not None and ref_rms > 0
                   else f"rms error {measured} m/s² measured")
            pre = [x.get("run_id") for x in m.get("pre_runs", [])]
            reasons = (m.get("acceptance") or {}).get("reasons") or []
            print(f"  run {run.id} {run.status}: {verdict}; TRS/RRS {rs.get('ratio_min', 0):.3f}.."
                  f"{rs.get('ratio_max', 0):.3f}, {err}"
                  + (f", pre-runs {pre}" if pre else "")
                  + (f"; {'; '.join(reasons)}" if reasons else ""))
            (out / f"run-{run.id}.json").write_text(json.dumps({"run": run, "spec": spec}, indent=1, default=str))
            saved = []
            for rid in [run.id] + pre:
                try:
                    saved.append(str(c.save_run_report(rid, out / f"run-{rid}-report.html")))
                except ShakeLabError as e:  # an unplayed run (a pre-run failed) has no signals
                    print(f"  no report of run {rid}: {e}")
            if saved:
                print("  report: " + ", ".join(saved))
            if verdict != "PASS":
                worst = max(worst, 3)
        return worst
    except ShakeLabError as e:
        print(f"earthquake error: {e}", file=sys.stderr)
        return 1
    finally:
        c.close()


if __name__ == "__main__":
    sys.exit(main())
