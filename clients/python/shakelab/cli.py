"""``python3 -m shakelab`` / ``shakelabctl``: the ShakeLab command line.

Exit status: 0 success; 1 an API or transport error (the problem is printed); 2 usage error;
3 a waited-for job ended but not ``completed`` (aborted, failed, interrupted).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from . import uff
from .client import DEFAULT_SIGNALS, ESTIMATORS, EXCITATIONS, Client
from .errors import ProblemError, ShakeLabError
from .helpers import acceptance_threshold, run_verdict, spec_at_level

EXIT_OK, EXIT_ERROR, EXIT_USAGE, EXIT_JOB_FAILED = 0, 1, 2, 3


# ---------------------------------------------------------------------------------- output
def _out(args, obj, human=None):
    if args.json or human is None:
        print(json.dumps(obj, indent=2, default=str))
    else:
        print(human)


def _fmt(v, spec=".4g"):
    return "-" if v is None else format(v, spec) if isinstance(v, (int, float)) else str(v)


class ProgressBar:
    """A one-line progress bar on a terminal; one line per 10 % otherwise (logs, pipes)."""

    def __init__(self, stream=sys.stderr, width=30):
        self.stream, self.width = stream, width
        self.tty = stream.isatty()
        self.last_decile = -1

    def update(self, label: str, frac: float | None, extra: str = ""):
        f = 0.0 if frac is None else min(max(frac, 0.0), 1.0)
        filled = int(round(f * self.width))
        bar = "#" * filled + "-" * (self.width - filled)
        pct = "  ? " if frac is None else f"{100 * f:3.0f}%"
        line = f"{label} [{bar}] {pct} {extra}".rstrip()
        if self.tty:
            self.stream.write("\r\x1b[2K" + line)
            self.stream.flush()
        elif int(f * 10) != self.last_decile:
            self.last_decile = int(f * 10)
            self.stream.write(line + "\n")
            self.stream.flush()

    def done(self):
        if self.tty:
            self.stream.write("\n")
            self.stream.flush()


def _wait(client: Client, job, timeout_s: float, quiet: bool):
    bar = None if quiet else ProgressBar()

    def cb(cur, frac):
        if bar:
            bar.update(f"{cur.kind} {cur.id} {cur.status:<9}", frac)

    try:
        return client.wait(job, timeout_s, progress=cb)
    finally:
        if bar:
            bar.done()


def _job_exit(job) -> int:
    return EXIT_OK if job.status == "completed" else EXIT_JOB_FAILED


# ---------------------------------------------------------------------------------- commands
def cmd_health(c: Client, a):
    h = c.health()
    _out(a, h, f"{h.get('status')}  version {h.get('version')}  plant {h.get('plant')}  ({c.base_url})")


def cmd_whoami(c: Client, a):
    w = c.whoami()
    _out(a, w, f"{w.get('name')} ({w.get('role')})")


def _table_line(t: dict) -> str:
    cj = t.get("current_job")
    job = f"{cj['type']} {cj['id']} {100 * (cj.get('progress') or 0):.0f}%" if cj else "no job"
    fault = t.get("fault")
    s = f"{t.get('table_name', '')}  {t.get('state')}  {job}  " \
        f"approved identification {_fmt(t.get('approved_identification_id'))}" \
        f"  plant {t.get('plant')}  pace {t.get('pace')}"
    if fault:
        s += f"\nFAULT {fault.get('reason')}: {fault.get('detail')} at {fault.get('at')}"
    return s


def cmd_table(c: Client, a):
    t = c.table()
    _out(a, t, _table_line(t))


def cmd_tables(c: Client, a):
    t = c.tables()
    lines = [f"{'':2}{'table':<24} {'specs':>6} {'identifications':>15} {'runs':>6}  last activity"]
    for i in t.get("items", []):
        mark = "* " if i.get("this_server") else "  "
        lines.append(f"{mark}{i.get('name', ''):<24} {i.get('specs', 0):>6} {i.get('identifications', 0):>15} "
                     f"{i.get('runs', 0):>6}  {i.get('last_activity_at') or '-'}")
    _out(a, t, "\n".join(lines))


def cmd_reset(c: Client, a):
    t = c.reset_table()
    _out(a, t, _table_line(t))


def _spec_line(s: dict) -> str:
    body = s.get("spec") or {}
    ref = body.get("reference") or {}
    ctl = body.get("controller") or {}
    summ = s.get("reference_summary") or {}
    return (f"{s.get('id'):>4}  {s.get('name', ''):<32.32}  {ref.get('kind', '?'):<10} "
            f"{ctl.get('kind', '?'):<9} level {_fmt(body.get('level_db'), '+g'):>4} dB  "
            f"{_fmt(summ.get('duration_s'), '.3g')} s  peak {_fmt(summ.get('peak_accel_m_s2'), '.3g')} m/s²"
            f"  accept {_fmt(acceptance_threshold(s))} m/s²")


def cmd_specs_create(c: Client, a):
    body = json.loads(Path(a.file).read_text()) if a.file != "-" else json.load(sys.stdin)
    if a.name:
        body["name"] = a.name
    if a.level_db is not None:
        body["level_db"] = a.level_db
    s = c.create_spec(body)
    _out(a, s, "created " + _spec_line(s))


def cmd_specs_list(c: Client, a):
    page = c.list_specs(limit=a.limit, offset=a.offset, table=a.table)
    lines = [_spec_line(s) for s in page["items"]]
    lines.append(f"({len(page['items'])} of {page.get('total')})")
    _out(a, page, "\n".join(lines))


def cmd_specs_show(c: Client, a):
    s = c.get_spec(a.id)
    print(json.dumps(s, indent=2, default=str))


def cmd_specs_delete(c: Client, a):
    c.delete_spec(a.id)
    _out(a, {"deleted": a.id}, f"deleted spec {a.id}")


def _ident_line(i: dict) -> str:
    q = i.get("quality") or {}
    return (f"{i.get('id'):>4}  {i.get('status', ''):<11} {'APPROVED' if i.get('approved') else '':<8} "
            f"min coherence {_fmt(q.get('min_coherence_in_band'), '.3f')}  "
            f"estimator {q.get('estimator', '-')}  "
            f"created {i.get('created_at', '')} by {i.get('created_by', '')}")


def cmd_identify(c: Client, a):
    req = {}
    for k, v in (("blocks", a.blocks), ("block_duration_s", a.block_duration), ("amplitude_v", a.amplitude),
                 ("estimator", a.estimator), ("excitation", a.excitation),
                 ("rest_duration_s", a.rest_duration), ("duty_cycle", a.duty_cycle)):
        if v is not None:
            req[k] = v
    if a.band:
        req["band_hz"] = a.band
    if a.noise or a.seed is not None:
        req["simulation"] = {"noise": bool(a.noise), "seed": a.seed if a.seed is not None else 1}
    ident = c.start_identification(req)
    if not (a.wait or a.approve):
        _out(a, ident, f"identification {ident.id} {ident.status}")
        return EXIT_OK
    ident = _wait(c, ident, a.timeout_wait, a.quiet)
    if a.approve and ident.status == "completed":
        ident = c.approve_identification(ident.id)
    _out(a, ident, _ident_line(ident))
    return _job_exit(ident)


def cmd_identifications_list(c: Client, a):
    page = c.list_identifications(limit=a.limit, offset=a.offset, table=a.table)
    lines = [_ident_line(i) for i in page["items"]] + [f"({len(page['items'])} of {page.get('total')})"]
    _out(a, page, "\n".join(lines))


def cmd_identifications_show(c: Client, a):
    print(json.dumps(c.get_identification(a.id), indent=2, default=str))


def cmd_approve(c: Client, a):
    i = c.approve_identification(a.id)
    _out(a, i, "approved " + _ident_line(i))


def _run_line(r: dict) -> str:
    m = r.get("metrics") or {}
    verdict, reason = run_verdict(r)
    reason = f" ({reason})" if reason else ""
    return (f"{r.get('id'):>4}  spec {r.get('spec_id'):>3}  {r.get('status', ''):<11} level "
            f"{_fmt(r.get('level_db'), '+g'):>4} dB  RMS error {_fmt(m.get('accel_error_rms_m_s2'))} m/s²  "
            f"peak x {_fmt(m.get('peak_displacement_m'), '.3g')} m  {verdict}{reason}")


def cmd_run(c: Client, a):
    spec = c.get_spec(a.spec)
    if a.level_db is not None:
        spec, created = spec_at_level(c, spec, a.level_db)
        if not a.quiet:
            print(f"{'created' if created else 'using'} spec {spec.id} '{spec.get('name')}'", file=sys.stderr)
    sim = None
    if a.noise or a.seed is not None:
        sim = {"noise": bool(a.noise), "seed": a.seed if a.seed is not None else 1}
    run = c.start_run(spec.id, a.identification, simulation=sim, pace=a.pace)
    if not a.wait:
        _out(a, run, f"run {run.id} {run.status}")
        return EXIT_OK
    run = _wait(c, run, a.timeout_wait, a.quiet)
    _out(a, run, _run_line(run))
    return _job_exit(run)


def cmd_runs_list(c: Client, a):
    page = c.list_runs(limit=a.limit, offset=a.offset, spec_id=a.spec, table=a.table)
    lines = [_run_line(r) for r in page["items"]] + [f"({len(page['items'])} of {page.get('total')})"]
    _out(a, page, "\n".join(lines))


def cmd_runs_delete(c: Client, a):
    c.delete_run_signals(a.id)
    print(f"deleted the signals of run {a.id}; the run and its metrics stay")


def cmd_export(c: Client, a):
    data = c.export_run(a.id) if a.kind == "run" else c.export_identification(a.id)
    out = a.out or f"{a.kind}{a.id}.nc"
    if out == "-":
        sys.stdout.buffer.write(data)
        return
    Path(out).write_bytes(data)
    print(f"wrote {out}: netCDF-4, {len(data)} bytes ({a.kind} {a.id})")


def cmd_runs_show(c: Client, a):
    print(json.dumps(c.get_run(a.id), indent=2, default=str))


def cmd_abort(c: Client, a):
    run_id = a.run
    if run_id is None:
        cj = c.table().get("current_job")
        if not cj or cj.get("type") != "run":
            print("no run in progress", file=sys.stderr)
            return EXIT_ERROR
        run_id = cj["id"]
    r = c.abort_run(run_id)
    _out(a, r, f"run {r.id} {r.status} (abort requested)")


def cmd_signals(c: Client, a):
    names = a.names.split(",") if a.names else list(DEFAULT_SIGNALS)
    text = c.run_signals_csv(a.run, names, a.decimate)
    if a.out == "-":
        sys.stdout.write(text)
    else:
        Path(a.out).write_text(text)
        rows = max(text.count("\n") - 1, 0)
        print(f"wrote {a.out}: {rows} rows, columns {text.splitlines()[0] if text else ''}")


def cmd_report(c: Client, a):
    path = c.save_run_report(a.run, a.out)
    _out(a, {"run": a.run, "path": str(path)},
         f"wrote {path}: the test report of run {a.run} (HTML, {path.stat().st_size} bytes)")


def cmd_plots(c: Client, a):
    run = c.get_run(a.run)
    spec = c.get_spec(run["spec_id"]) if run.get("spec_id") is not None else None
    sig = c.run_signals(a.run, ["aref", "a", "err"], a.decimate)
    from . import report as _report  # matplotlib: imported only when plotting

    paths = _report.run_report(run, spec, sig, a.out)
    _out(a, [str(p) for p in paths], "\n".join(f"wrote {p}" for p in paths))


def cmd_report_identification(c: Client, a):
    ident = c.get_identification(a.id)
    frf = c.identification_frf(a.id, a.decimate)
    from . import report as _report

    paths = _report.identification_report(ident, frf, a.out)
    _out(a, [str(p) for p in paths], "\n".join(f"wrote {p}" for p in paths))


def cmd_export_frf(c: Client, a):
    funcs = [f.strip() for f in a.functions.split(",") if f.strip()]
    bad = [f for f in funcs if f not in uff.AXES]
    if bad:
        raise SystemExit(f"unknown function(s) {bad}; choose from {sorted(uff.AXES)}")
    frf = c.identification_frf(a.id, a.decimate)
    if a.format == "uff58":
        text = uff.write_uff58(frf, funcs, title=f"ShakeLab identification {a.id}")
    else:
        text = uff.write_csv(frf, funcs)
    if not a.out or a.out == "-":  # stdout, so `export-frf 1 > ident1.uff` works
        sys.stdout.write(text)
    else:
        Path(a.out).write_text(text)
        print(f"wrote {a.out}: {len(frf.freq_hz)} frequencies, {', '.join(funcs)} ({a.format})")


def cmd_watch(c: Client, a):
    """Live table state: one redrawn status line, events printed as they happen."""
    stream = sys.stdout
    tty = stream.isatty()
    thresholds: dict = {}
    last_poll, cur_progress = 0.0, None
    seen_job, started = False, time.monotonic()
    frames = 0
    dropped = 0  # the server reports frames lost since the previous frame; keep the total
    last_print = 0.0

    def threshold_of(job):
        key = (job.get("type"), job.get("id"))
        if key not in thresholds:
            thr = None
            if job.get("type") == "run":
                try:
                    thr = acceptance_threshold(c.get_spec(c.get_run(job["id"])["spec_id"]))
                except ShakeLabError:
                    thr = None
            thresholds[key] = thr
        return thresholds[key]

    idle_at = None
    with c.telemetry(rate_hz=a.rate, timeout_s=a.idle_timeout) as tm:
        for msg in tm:
            now = time.monotonic()
            if idle_at is not None and now - idle_at > 1.0:
                return EXIT_OK
            kind = msg.get("type")
            if kind == "hello":
                print(f"connected to {c.base_url}: {msg.get('frame_rate_hz')} frames/s, "
                      f"{msg.get('rate_hz')} samples/s", file=stream, flush=True)
            elif kind == "event":
                job = msg.get("job") or {}
                detail = f": {msg.get('reason')}" if msg.get("reason") else ""
                detail += f" — {msg.get('detail')}" if msg.get("detail") else ""
                if tty:
                    stream.write("\r\x1b[2K")
                print(f"! {msg.get('event')} {job.get('type', '')} {job.get('id', '')}{detail}"
                      f" at t={_fmt(msg.get('t_s'), '.3f')} s", file=stream, flush=True)
                if msg.get("event") == "job_finished" and a.until_idle:
                    return EXIT_OK
            elif kind == "state":
                if tty:
                    stream.write("\r\x1b[2K")
                job = msg.get("job") or {}
                print(f"state {msg.get('state')} {job.get('type', '')} {job.get('id', '')}".rstrip(), file=stream, flush=True)
                if msg.get("state") == "idle" and a.until_idle and seen_job and idle_at is None:
                    # The table may be idle again a moment before the job's own
                    # job_finished event has been pumped out: wait for it up to 1 s.
                    idle_at = now
            elif kind == "frame":
                frames += 1
                dropped += int(msg.get("dropped") or 0)
                job = msg.get("job")
                if job:
                    seen_job = True
                if job and now - last_poll > 0.5:
                    last_poll = now
                    try:
                        cj = c.table().get("current_job") or {}
                        cur_progress = cj.get("progress") if cj.get("id") == job.get("id") else None
                    except ShakeLabError:
                        cur_progress = None
                s = msg.get("samples") or {}
                last = {k: (float(v[-1]) if len(v) else None) for k, v in s.items()}
                rms = msg.get("rms_error_m_s2")
                thr = threshold_of(job) if job else None
                verdict = "" if rms is None or thr is None else ("ok" if rms <= thr else "OVER")
                t_end = frame_end(msg)
                head = f"{msg.get('state', '?'):<11}"
                tail = (f"t={t_end:8.2f} s  a={_fmt(last.get('a'), '+7.3f')} m/s²  "
                        f"x={_fmt(None if last.get('x') is None else 1e3 * last['x'], '+7.2f')} mm  "
                        f"RMS err {_fmt(rms, '.3f')}"
                        f"{'' if thr is None else f' / {thr:.3f}'} m/s² {verdict}"
                        f"{'  dropped ' + str(dropped) if dropped else ''}")
                if job:
                    frac = min(max(cur_progress or 0.0, 0.0), 1.0)
                    n = int(round(frac * 20))
                    head += f"{job.get('type')} {job.get('id')} [{'#' * n}{'-' * (20 - n)}] {100 * frac:3.0f}%  "
                line = head + tail
                if tty:
                    stream.write("\r\x1b[2K" + line)
                    stream.flush()
                elif now - last_print >= 1.0:
                    last_print = now
                    print(line, file=stream, flush=True)
            if a.duration is not None and now - started >= a.duration:
                break
    if tty:
        stream.write("\n")
    if a.min_frames and frames < a.min_frames:
        print(f"only {frames} frames received", file=sys.stderr)
        return EXIT_ERROR
    return EXIT_OK


def frame_end(msg) -> float:
    n = max((len(v) for v in (msg.get("samples") or {}).values()), default=0)
    return float(msg.get("t0_s") or 0.0) + n * float(msg.get("dt_s") or 0.0)


# ---------------------------------------------------------------------------------- parser
def _globals(p, argparse_defaults: bool):
    d = (lambda v: v) if argparse_defaults else (lambda v: argparse.SUPPRESS)
    p.add_argument("--url", default=d(os.environ.get("SHAKELAB_URL", "http://127.0.0.1:8080")),
                   help="server base URL (env SHAKELAB_URL; default http://127.0.0.1:8080)")
    p.add_argument("--token", default=d(None),
                   help="bearer token (default: env SHAKELAB_TOKEN, file in SHAKELAB_TOKEN_FILE, "
                        "or DATA_DIR/engineer.token with DATA_DIR from --data-dir/SHAKELAB_DATA_DIR/./data)")
    p.add_argument("--data-dir", default=d(None), help="server data directory holding engineer.token")
    p.add_argument("--timeout", type=float, default=d(10.0), help="per-request timeout in s")
    p.add_argument("--json", action="store_true", default=d(False), help="print JSON instead of text")
    p.add_argument("-q", "--quiet", action="store_true", default=d(False), help="no progress bar")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="shakelabctl", description="ShakeLab shake-table service client.")
    _globals(p, argparse_defaults=True)
    # The same options are accepted after the command too (`shakelabctl health --url ...`).
    common = argparse.ArgumentParser(add_help=False)
    _globals(common, argparse_defaults=False)
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def add(name, fn, help_):
        sp = sub.add_parser(name, help=help_, description=help_, parents=[common])
        sp.set_defaults(fn=fn)
        return sp

    def wait_opts(sp):
        sp.add_argument("--wait", action="store_true", help="wait for the job to finish, with a progress bar")
        sp.add_argument("--timeout-wait", type=float, default=3600.0, help="s to wait (default %(default)s)")

    def paging(sp):
        sp.add_argument("--limit", type=int, default=50)
        sp.add_argument("--offset", type=int, default=0)
        sp.add_argument("--table", help="a table of a shared archive, or '*' for all "
                                        "(default: the server's own)")

    add("health", cmd_health, "service health (no token needed)")
    add("whoami", cmd_whoami, "name and role of the token")
    add("table", cmd_table, "table state, current job, approved identification")
    add("tables", cmd_tables, "the tables of the server's archive (* marks the server's own)")
    add("reset", cmd_reset, "clear a table fault (operator)")

    specs = sub.add_parser("specs", help="test specifications", parents=[common]).add_subparsers(dest="sub", required=True)
    sp = specs.add_parser("create", help="create a spec from a JSON file", parents=[common])
    sp.add_argument("--file", required=True, help="spec JSON file ('-' for stdin)")
    sp.add_argument("--name", help="override the name")
    sp.add_argument("--level-db", type=float, help="override level_db")
    sp.set_defaults(fn=cmd_specs_create)
    sp = specs.add_parser("list", help="list specs", parents=[common])
    paging(sp)
    sp.set_defaults(fn=cmd_specs_list)
    sp = specs.add_parser("show", help="show one spec as JSON", parents=[common])
    sp.add_argument("id", type=int)
    sp.set_defaults(fn=cmd_specs_show)
    sp = specs.add_parser("delete", help="delete a spec no run uses", parents=[common])
    sp.add_argument("id", type=int)
    sp.set_defaults(fn=cmd_specs_delete)

    sp = add("identify", cmd_identify, "start an identification (defaults from the server config)")
    sp.add_argument("--blocks", type=int)
    sp.add_argument("--block-duration", type=float, help="s per block")
    sp.add_argument("--band", type=float, nargs=2, metavar=("F0_HZ", "F1_HZ"))
    sp.add_argument("--amplitude", type=float, help="peak excitation voltage, V")
    sp.add_argument("--estimator", choices=ESTIMATORS,
                    help="auto (server default): Hv when the noise floor at rest would bias H1, else H1")
    sp.add_argument("--excitation", choices=EXCITATIONS, help="flat or shaped (raised above the spool corner)")
    sp.add_argument("--rest-duration", type=float, help="s of sensors at rest first (noise floor); 0 = none")
    sp.add_argument("--duty-cycle", type=float)
    sp.add_argument("--noise", action="store_true", help="simulated plant: sensor noise on")
    sp.add_argument("--seed", type=int, help="simulated plant: noise seed")
    sp.add_argument("--approve", action="store_true", help="wait, then approve if completed (engineer)")
    wait_opts(sp)

    idents = sub.add_parser("identifications", help="list/show identifications", parents=[common]).add_subparsers(dest="sub", required=True)
    sp = idents.add_parser("list", parents=[common])
    paging(sp)
    sp.set_defaults(fn=cmd_identifications_list)
    sp = idents.add_parser("show", parents=[common])
    sp.add_argument("id", type=int)
    sp.set_defaults(fn=cmd_identifications_show)

    sp = add("approve", cmd_approve, "approve a completed identification (engineer)")
    sp.add_argument("id", type=int)

    sp = add("run", cmd_run, "run a spec with the approved (or given) identification")
    sp.add_argument("spec", type=int, help="spec id")
    sp.add_argument("--identification", type=int, help="identification id (default: the approved one)")
    sp.add_argument("--level-db", type=float,
                    help="run at this level: uses (or creates) the copy of the spec at that level, "
                         "since specs are immutable")
    sp.add_argument("--noise", action="store_true", help="simulated plant: sensor noise on")
    sp.add_argument("--seed", type=int, help="simulated plant: noise seed")
    sp.add_argument("--pace", choices=["fast", "realtime"])
    wait_opts(sp)

    runs = sub.add_parser("runs", help="list/show runs", parents=[common]).add_subparsers(dest="sub", required=True)
    sp = runs.add_parser("list", parents=[common])
    paging(sp)
    sp.add_argument("--spec", type=int, help="only runs of this spec")
    sp.set_defaults(fn=cmd_runs_list)
    sp = runs.add_parser("show", parents=[common])
    sp.add_argument("id", type=int)
    sp.set_defaults(fn=cmd_runs_show)
    sp = runs.add_parser("delete", help="delete a finished run's signals (engineer); the run, "
                                        "its metrics and an audit entry stay", parents=[common])
    sp.add_argument("id", type=int)
    sp.set_defaults(fn=cmd_runs_delete)

    sp = add("abort", cmd_abort, "abort a run (default: the current one); the drive fades out")
    sp.add_argument("run", type=int, nargs="?")

    sp = add("watch", cmd_watch, "live table state and running RMS error (Ctrl-C to stop)")
    sp.add_argument("--rate", type=float, default=50.0, help="telemetry samples/s (default %(default)s)")
    sp.add_argument("--duration", type=float, help="stop after this many s")
    sp.add_argument("--until-idle", action="store_true", help="stop when the current job finishes")
    sp.add_argument("--idle-timeout", type=float, default=None, help="give up if no message for this many s")
    sp.add_argument("--min-frames", type=int, default=0, help="exit 1 if fewer frames arrived")

    sp = add("signals", cmd_signals, "archived signals of a finished run as CSV")
    sp.add_argument("run", type=int)
    sp.add_argument("--out", required=True, help="CSV file ('-' for stdout)")
    sp.add_argument("--names", help=f"comma-separated (default {','.join(DEFAULT_SIGNALS)})")
    sp.add_argument("--decimate", type=int)

    sp = add("report", cmd_report, "save a finished run's test report (the server's HTML page)")
    sp.add_argument("run", type=int)
    sp.add_argument("-o", "--out", help="output file, or a directory (default runID-report.html)")

    sp = add("plots", cmd_plots, "PNG plots of a finished run (matplotlib, drawn here)")
    sp.add_argument("run", type=int)
    sp.add_argument("--out", required=True, help="output directory")
    sp.add_argument("--decimate", type=int)

    sp = add("report-identification", cmd_report_identification, "PNG plots of an identification")
    sp.add_argument("id", type=int)
    sp.add_argument("--out", required=True, help="output directory")
    sp.add_argument("--decimate", type=int)

    sp = add("export", cmd_export, "a run or an identification as a netCDF-4 file "
                                   "(netCDF4-python, xarray)")
    sp.add_argument("kind", choices=["run", "identification"])
    sp.add_argument("id", type=int)
    sp.add_argument("--out", help="output file (default KINDID.nc; '-' for standard output)")

    sp = add("export-frf", cmd_export_frf, "export an identification's spectra (UFF 58 or CSV)")
    sp.add_argument("id", type=int)
    sp.add_argument("--format", choices=["uff58", "csv"], default="uff58")
    sp.add_argument("--functions", default="frf,if", help="comma-separated of af,frf,if,voltage_frf,"
                                                          "coherence (default %(default)s)")
    sp.add_argument("--out", help="output file (default: standard output)")
    sp.add_argument("--decimate", type=int)
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    client = Client(args.url, args.token, args.timeout, data_dir=args.data_dir)
    try:
        rc = args.fn(client, args)
        return EXIT_OK if rc is None else int(rc)
    except ProblemError as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_ERROR
    except (ShakeLabError, TimeoutError, OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return EXIT_ERROR
    except KeyboardInterrupt:
        return 130
    finally:
        client.close()
