#!/usr/bin/python3
"""Test campaign: identification, approval, then a level ladder of one spec.

    clients/python/examples/campaign.py --spec clients/python/examples/specs/paper-random.json \
        --levels -12 -6 -3 0 --out reports/campaign

1. Uses the approved identification, or runs one (``--blocks``, ``--block-duration``, ...) and
   approves it (needs an engineer token; the server's DATA_DIR/engineer.token is found by default).
2. Runs the spec at each level (low to high). Specs are immutable, so each level is its own spec
   ``"<name> @<level> dB"``, created once and reused.
3. Stops the ladder at the first level that does not PASS by the server's own verdict
   (``metrics.acceptance_passed``: completed and every criterion of the spec met; an aborted or
   failed run is INCOMPLETE and never passes), or that the server refuses to start (409 busy or
   fault, 422 infeasible at that level): the levels that completed are still summarised.
4. Prints a summary table and writes a report: per-run PNGs (each titled with its verdict and
   test conditions), the identification's plots, ``summary.csv``, ``summary.md``, ``summary.json``.

Rerunnable: a level is not run again when the archive holds a completed run of exactly the same
conditions (spec and level, identification, simulated noise and seed, pacing); anything that
differs is a different test and runs. ``--force`` runs every level anew. Exit status: 0 every
level passed; 3 the ladder stopped on a level that did not pass or was refused; 1 an error.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

from shakelab import Client, ShakeLabError  # noqa: E402
from shakelab import report  # noqa: E402
from shakelab.cli import ProgressBar  # noqa: E402
from shakelab.client import ESTIMATORS, EXCITATIONS  # noqa: E402
from shakelab.errors import ProblemError  # noqa: E402
from shakelab.helpers import (acceptance_threshold, ensure_identification, run_conditions,  # noqa: E402
                              run_verdict, spec_at_level, wait_table_idle)

HERE = Path(__file__).resolve().parent


def progress_printer(quiet: bool):
    bar = None if quiet else ProgressBar()

    def cb(job, frac):
        if bar:
            bar.update(f"{job.kind} {job.id} {job.status:<9}", frac)
            if job.status in job.FINAL:
                bar.done()

    return cb


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--url", default=os.environ.get("SHAKELAB_URL", "http://127.0.0.1:8080"))
    ap.add_argument("--token", default=None, help="default: SHAKELAB_TOKEN or the server's token file")
    ap.add_argument("--data-dir", default=None, help="server data dir holding engineer.token")
    ap.add_argument("--spec", default=str(HERE / "specs" / "paper-random.json"), help="spec JSON file")
    ap.add_argument("--levels", type=float, nargs="+", default=[-12, -6, -3, 0], help="dB, run low to high")
    ap.add_argument("--out", default="reports/campaign", help="report directory")
    ap.add_argument("--new-identification", action="store_true", help="identify even if one is approved")
    ap.add_argument("--force", action="store_true", help="run every level, even one the archive already holds")
    ap.add_argument("--blocks", type=int)
    ap.add_argument("--block-duration", type=float, help="s")
    ap.add_argument("--band", type=float, nargs=2, metavar=("F0_HZ", "F1_HZ"))
    ap.add_argument("--estimator", choices=ESTIMATORS,
                    help="auto (server default): Hv when the noise floor at rest would bias H1, else H1")
    ap.add_argument("--excitation", choices=EXCITATIONS, help="identification excitation (server default)")
    ap.add_argument("--noise", action="store_true", help="simulated plant: sensor noise on (identification and runs)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=3600, help="s to wait for each job")
    ap.add_argument("--no-report", action="store_true", help="skip the PNG plots")
    ap.add_argument("-q", "--quiet", action="store_true")
    a = ap.parse_args(argv)

    c = Client(a.url, a.token, data_dir=a.data_dir)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    base = json.loads(Path(a.spec).read_text())
    sim = {"noise": bool(a.noise), "seed": a.seed}
    try:
        h = c.health()
        print(f"server {c.base_url}: {h.get('status')}, plant {h.get('plant')}, version {h.get('version')}")
        req = {k: v for k, v in (("blocks", a.blocks), ("block_duration_s", a.block_duration),
                                 ("band_hz", a.band), ("estimator", a.estimator),
                                 ("excitation", a.excitation)) if v is not None}
        req["simulation"] = sim
        ident, _ = ensure_identification(c, req, new=a.new_identification, timeout_s=a.timeout,
                                         progress=progress_printer(a.quiet))
        rows, stopped = [], None
        for level in sorted(a.levels):
            spec, thr = None, acceptance_threshold(base)
            want = {"spec_id": None, "level_db": float(level), "identification_id": ident.id,
                    "noise": sim["noise"], "seed": sim["seed"], "pace": None}
            try:
                # The server checks a level when its spec is made (422: beyond the table) and
                # when its run starts (409 busy or fault, 422 infeasible).
                spec, created = spec_at_level(c, base, level)
                want["spec_id"] = spec.id
                done = [] if a.force else [r for r in c.iter_runs(spec_id=spec.id)
                                           if r.status == "completed" and run_conditions(r) == want]
                if not done:
                    wait_table_idle(c, a.timeout)
                    run = c.start_run(spec.id, ident.id, simulation=sim)
            except ProblemError as e:
                if e.status not in (409, 422):
                    raise
                # A refusal is a result of the ladder, not a crash of the script: the levels
                # already done stand and are summarised below.
                why = e.detail or e.title
                rows.append({"level_db": level, "spec_id": spec.id if spec else None, "run_id": None,
                             "status": "refused", "verdict": "REFUSED", "why": why, **_conditions(want),
                             "rms_error_m_s2": None, "threshold_m_s2": thr, "peak_displacement_m": None,
                             "peak_accel_m_s2": None, "passed": False, "origin": "refused",
                             "abort_reason": None})
                stopped = f"stopped at {level:+g} dB: the server refused it ({e.status}: {why})"
                break
            if done:
                run = max(done, key=lambda r: r.id)
                origin = "archived"
                print(f"level {level:+g} dB: run {run.id} of spec {spec.id} has these exact conditions; skipped")
            else:
                print(f"level {level:+g} dB: spec {spec.id} ({'new' if created else 'existing'}), run {run.id}")
                run = c.wait(run, a.timeout, progress=progress_printer(a.quiet))
                origin = "new"
            m = run.get("metrics") or {}
            rms = m.get("accel_error_rms_m_s2")
            verdict, why = run_verdict(run)
            # The server's verdict is the claim; a spec without criteria passes once it completed.
            ok = verdict == "PASS" or (verdict == "" and run.status == "completed")
            rows.append({"level_db": level, "spec_id": spec.id, "run_id": run.id, "status": run.status,
                         "verdict": verdict or ("PASS" if ok else ""), "why": why,
                         **_conditions(run_conditions(run)),
                         "rms_error_m_s2": rms, "threshold_m_s2": thr,
                         "peak_displacement_m": m.get("peak_displacement_m"),
                         "peak_accel_m_s2": m.get("peak_accel_m_s2"), "passed": ok, "origin": origin,
                         "abort_reason": run.get("abort_reason")})
            if not a.no_report and run.status in ("completed", "aborted"):
                try:
                    sig = c.run_signals(run.id, ["aref", "a", "err"])
                    report.run_report(run, spec, sig, out / f"run-{run.id}_level{level:+g}dB")
                except ShakeLabError as e:
                    print(f"  (no plots for run {run.id}: {e})")
            if not ok:
                stopped = f"stopped at {level:+g} dB: run {run.id} {verdict or run.status}" + (f" ({why})" if why else "")
                break
        if not a.no_report:
            report.identification_report(ident, c.identification_frf(ident.id), out / f"identification-{ident.id}")
    except ShakeLabError as e:
        print(f"campaign error: {e}", file=sys.stderr)
        return 1
    finally:
        c.close()

    print()
    head = (f"{'level dB':>8} {'spec':>5} {'run':>5} {'ident':>5} {'noise':>5} {'seed':>4} {'status':<10} "
            f"{'RMS err':>9} {'accept':>7} {'peak x mm':>9}  verdict")
    print(head)
    print("-" * len(head))
    fmt = lambda v, f: "-" if v is None else format(v, f)
    for r in rows:
        print(f"{r['level_db']:>+8g} {fmt(r['spec_id'], '>5')} {fmt(r['run_id'], '>5')} {fmt(r['identification_id'], '>5')} "
              f"{'on' if r['noise'] else 'off':>5} {fmt(r['seed'], '>4')} {r['status']:<10} "
              f"{fmt(r['rms_error_m_s2'], '9.4f')} {fmt(r['threshold_m_s2'], '7.3f')} "
              f"{fmt(None if r['peak_displacement_m'] is None else 1e3 * r['peak_displacement_m'], '9.2f')}  "
              f"{r['verdict']}{' (archived)' if r['origin'] == 'archived' else ''}")
    passed = [r for r in rows if r["passed"]]
    if stopped:
        print(stopped)
        print("levels that passed: " + (", ".join(f"{r['level_db']:+g} dB (run {r['run_id']})" for r in passed)
                                          if passed else "none"))
    else:
        print(f"all {len(rows)} levels passed")
    with open(out / "summary.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]) if rows else ["level_db"])
        w.writeheader()
        w.writerows(rows)
    md = ["# Campaign summary", "", f"spec file `{a.spec}`, identification {ident.id}, server {a.url}", "",
          "| level dB | spec | run | identification | noise | seed | status | RMS error m/s² | acceptance m/s² | verdict |",
          "|---:|---:|---:|---:|---|---:|---|---:|---:|---|"]
    md += [f"| {r['level_db']:+g} | {fmt(r['spec_id'], '')} | {fmt(r['run_id'], '')} | {fmt(r['identification_id'], '')} | "
           f"{'on' if r['noise'] else 'off'} | {fmt(r['seed'], '')} | {r['status']} | "
           f"{fmt(r['rms_error_m_s2'], '.4f')} | {fmt(r['threshold_m_s2'], 'g')} | "
           f"{r['verdict']}{': ' + r['why'] if r['why'] else ''} |" for r in rows]
    md += ["", stopped or f"All {len(rows)} levels passed.", ""]
    (out / "summary.md").write_text("\n".join(md))
    (out / "summary.json").write_text(json.dumps({"identification_id": ident.id, "rows": rows,
                                                  "stopped": stopped}, indent=2))
    print(f"report in {out}/")
    return 3 if stopped else 0


def _conditions(c: dict) -> dict:
    return {"identification_id": c["identification_id"], "noise": c["noise"], "seed": c["seed"],
            "pace": c["pace"]}


if __name__ == "__main__":
    sys.exit(main())
