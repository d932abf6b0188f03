#!/usr/bin/python3
"""Earthquake record test: upload a PEER NGA .AT2 record, scale it, run it, report.

    clients/python/examples/earthquake.py --at2 tests/data/elcentro-1940-ns.at2 --scale 0.5
    clients/python/examples/earthquake.py --synthetic --pga-g 0.1      # a small record made here

The record goes to the server as AT2 text (``reference: {"kind": "record", "format": "at2",
"text": ..., "scale": s}``); the server converts g to m/s², multiplies by ``scale`` and checks the
stroke by band-limited integration. ``--target-pga`` chooses the scale from the record's own peak.
With ``--auto-scale`` a record the server refuses as beyond the table (422) is retried at 90 % of
the largest scale the server's answer names (or half the scale), up to four times. Uses the approved identification (or makes and approves one, like
campaign.py). Exit status: 0 run completed and passed; 3 completed but failed acceptance, or did
not complete; 1 an error.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

from shakelab import Client, ShakeLabError, ValidationError  # noqa: E402
from shakelab import at2, report  # noqa: E402
from shakelab.cli import ProgressBar  # noqa: E402
from shakelab.helpers import ensure_identification, find_or_create_spec, wait_table_idle  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--url", default=os.environ.get("SHAKELAB_URL", "http://127.0.0.1:8080"))
    ap.add_argument("--token", default=None)
    ap.add_argument("--data-dir", default=None, help="server data dir holding engineer.token")
    src = ap.add_mutually_exclusive_group()
    src.add_argument("--at2", help="PEER .AT2 file (e.g. /work/shared/data/elcentro-1940-ns.at2)")
    src.add_argument("--synthetic", action="store_true", help="make a small synthetic record (default)")
    ap.add_argument("--duration", type=float, default=8.0, help="synthetic record length, s")
    ap.add_argument("--pga-g", type=float, default=0.1, help="synthetic record peak, g")
    ap.add_argument("--seed", type=int, default=1, help="synthetic record / plant noise seed")
    sc = ap.add_mutually_exclusive_group()
    sc.add_argument("--scale", type=float, help="scale factor applied to the record")
    sc.add_argument("--target-pga", type=float, help="scale the record to this peak, m/s²")
    ap.add_argument("--auto-scale", action="store_true", help="halve the scale when the server refuses it (422)")
    ap.add_argument("--accept", type=float, default=0.5, help="acceptance RMS error, m/s² (default %(default)s)")
    ap.add_argument("--abort", type=float, default=3.0, help="abort RMS error, m/s² (default %(default)s)")
    ap.add_argument("--gains", type=float, nargs=3, default=[3, 2, 1], metavar=("KD", "KV", "KA"),
                    help="TVC gains (default %(default)s)")
    ap.add_argument("--noise", action="store_true", help="simulated plant: sensor noise on")
    ap.add_argument("--blocks", type=int, help="identification blocks if one must be made")
    ap.add_argument("--block-duration", type=float, help="identification block length, s")
    ap.add_argument("--out", default="reports/earthquake", help="report directory")
    ap.add_argument("--timeout", type=float, default=3600)
    ap.add_argument("-q", "--quiet", action="store_true")
    a = ap.parse_args(argv)

    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    if a.at2:
        text = Path(a.at2).read_text()
        label = Path(a.at2).stem
    else:
        acc = at2.synthetic(a.duration, 0.01, a.pga_g, a.seed)
        text = at2.format_at2(acc, 0.01, f"ShakeLab synthetic ground motion, seed {a.seed}, {a.pga_g} g")
        label = f"synthetic-s{a.seed}"
        (out / f"{label}.at2").write_text(text)
    rec = at2.parse(text)
    scale = a.scale if a.scale is not None else (a.target_pga / rec.pga_m_s2 if a.target_pga else 1.0)
    print(f"record {label}: {len(rec.accel_g)} points, dt {rec.dt_s} s, {rec.duration_s:.2f} s, "
          f"PGA {rec.pga_m_s2:.3f} m/s² ({rec.pga_m_s2 / at2.G_M_S2:.3f} g); scale {scale:.4g}")

    c = Client(a.url, a.token, data_dir=a.data_dir)
    bar = None if a.quiet else ProgressBar()

    def cb(job, frac):
        if bar:
            bar.update(f"{job.kind} {job.id} {job.status:<9}", frac)
            if job.status in job.FINAL:
                bar.done()

    try:
        spec = None
        for attempt in range(5 if a.auto_scale else 1):
            body = {"name": f"eq {label} x{scale:.4g}",
                    "reference": {"kind": "record", "format": "at2", "text": text, "scale": scale},
                    "controller": {"kind": "fl_tvc", "tvc_gains": dict(zip(("kd", "kv", "ka"), a.gains))},
                    "acceptance": {"accel_error_rms_m_s2": a.accept, "abort_accel_error_rms_m_s2": a.abort},
                    "level_db": 0}
            try:
                spec, created = find_or_create_spec(c, body)
                break
            except ValidationError as e:
                print(f"server refused scale {scale:.4g}: {e.detail}")
                for err in e.errors:
                    if err.get("message") != e.detail:
                        print(f"  {err.get('field')}: {err.get('message')}")
                if not a.auto_scale or attempt == 4:
                    return 1
                # The server names the largest factor that fits ("scale it by at most F"); keep a
                # 10 % margin under it, or halve when it does not say.
                m = re.search(r"scale it by at most ([0-9.eE+-]+)", e.detail + " ".join(
                    str(x.get("message", "")) for x in e.errors))
                factor = float(m.group(1)) * 0.9 if m else 0.5
                scale *= min(max(factor, 1e-3), 0.9)
        s = spec.get("reference_summary") or {}
        print(f"spec {spec.id} '{spec.get('name')}' ({'created' if created else 'existing'}): "
              f"{s.get('duration_s')} s, peak {s.get('peak_accel_m_s2')} m/s², "
              f"peak velocity {s.get('peak_velocity_m_s')} m/s, peak displacement {s.get('peak_displacement_m')} m")
        expected = rec.pga_m_s2 * scale
        got = s.get("peak_accel_m_s2")
        if got is not None and abs(got - expected) > 0.05 * expected:
            print(f"note: server peak {got:.4g} m/s² differs from the record's {expected:.4g} m/s² "
                  "(conditioning of the record: filtering, tapers or resampling)")
        req = {k: v for k, v in (("blocks", a.blocks), ("block_duration_s", a.block_duration)) if v is not None}
        req["simulation"] = {"noise": bool(a.noise), "seed": a.seed}
        ident, _ = ensure_identification(c, req, timeout_s=a.timeout, progress=cb)
        wait_table_idle(c, a.timeout)
        run = c.start_run(spec.id, ident.id, simulation={"noise": bool(a.noise), "seed": a.seed})
        print(f"run {run.id} started")
        run = c.wait(run, a.timeout, progress=cb)
        m = run.get("metrics") or {}
        print(f"run {run.id} {run.status}: RMS error {m.get('accel_error_rms_m_s2')} m/s² "
              f"(acceptance {a.accept}), peak displacement {m.get('peak_displacement_m')} m, "
              f"peak accel {m.get('peak_accel_m_s2')} m/s²"
              + (f", abort {run.get('abort_reason')}: {run.get('abort_detail')}" if run.get("abort_reason") else ""))
        if run.status in ("completed", "aborted"):
            paths = report.run_report(run, spec, c.run_signals(run.id, ["aref", "a", "err"]), out / f"run-{run.id}")
            print("report: " + ", ".join(str(p) for p in paths))
        return 0 if run.status == "completed" and m.get("acceptance_passed", True) else 3
    except ShakeLabError as e:
        print(f"earthquake error: {e}", file=sys.stderr)
        return 1
    finally:
        c.close()


if __name__ == "__main__":
    sys.exit(main())
