"""The command line (python3 -m shakelab) end to end against the real server."""

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from conftest import PY_ROOT, SHORT_SPEC, run_cli, settle
from test_uff import read_uff58

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def assert_png(path: Path):
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC and len(data) > 10_000, path  # a real plot, not an empty canvas


def test_health_and_table(server):
    p = run_cli(server, "health")
    assert p.stdout.startswith("ok")
    p = run_cli(server, "--json", "table")
    assert json.loads(p.stdout)["state"] in ("idle", "identifying", "running", "fault")


def test_options_after_the_command_and_token_from_data_dir(server):
    env = server.env()
    env.pop("SHAKELAB_TOKEN")
    p = subprocess.run([sys.executable, "-m", "shakelab", "whoami", "--url", server.url, "--data-dir",
                        str(server.data_dir)], capture_output=True, text=True, env=env, cwd=str(PY_ROOT),
                       timeout=30)
    assert p.returncode == 0, p.stderr
    assert "engineer" in p.stdout


def test_wrapper_script(server):
    p = subprocess.run([str(PY_ROOT / "shakelabctl"), "--url", server.url, "health"], capture_output=True,
                       text=True, env=server.env(), timeout=30, cwd="/")
    assert p.returncode == 0 and p.stdout.startswith("ok"), p.stderr


def test_specs_create_list_show(server, tmp_path):
    f = tmp_path / "spec.json"
    f.write_text(json.dumps(dict(SHORT_SPEC, name="pytest-cli-spec")))
    p = run_cli(server, "--json", "specs", "create", "--file", f)
    sid = json.loads(p.stdout)["id"]
    assert "pytest-cli-spec" in run_cli(server, "specs", "list", "--limit", "500").stdout
    shown = json.loads(run_cli(server, "specs", "show", sid).stdout)
    assert shown["id"] == sid and shown["spec"]["reference"]["kind"] == "random"


def test_validation_error_is_reported_with_its_field(server, tmp_path):
    f = tmp_path / "bad.json"
    bad = dict(SHORT_SPEC, name="pytest-cli-bad")
    bad["reference"] = dict(SHORT_SPEC["reference"], band_hz=[1, 6000])
    f.write_text(json.dumps(bad))
    p = run_cli(server, "specs", "create", "--file", f, check=False)
    assert p.returncode == 1
    assert "422" in p.stderr and "/reference/band_hz/1" in p.stderr


def test_run_wait_at_level_then_signals_report(server, approved_ident, short_spec, tmp_path):
    settle(server.client())
    p = run_cli(server, "--json", "run", short_spec.id, "--wait", "--level-db", "-6")
    run = json.loads(p.stdout)
    assert run["status"] == "completed" and run["level_db"] == -6
    assert "run" in p.stderr and "100%" in p.stderr  # the progress bar (one line per 10 % off a tty)
    spec = server.client().get_spec(run["spec_id"])
    assert spec["spec"]["level_db"] == -6 and spec["name"] == f"{short_spec['name']} @-6 dB"
    # the same level again reuses the derived spec
    p2 = json.loads(run_cli(server, "--json", "run", short_spec.id, "--wait", "--level-db", "-6").stdout)
    assert p2["spec_id"] == run["spec_id"]

    out = tmp_path / "s.csv"
    run_cli(server, "signals", run["id"], "--out", out, "--names", "aref,a,err", "--decimate", "5")
    arr = np.loadtxt(out, delimiter=",", skiprows=1)
    assert out.read_text().splitlines()[0] == "t_s,aref,a,err"
    sig = server.client().run_signals(run["id"], ["a"], decimate=5)
    np.testing.assert_allclose(arr[:, 2], sig["a"], rtol=1e-6, atol=1e-9)

    rep = tmp_path / "plots"
    run_cli(server, "plots", run["id"], "--out", rep)
    for name in ("accel.png", "error_time.png", "error_spectrum.png"):
        assert_png(rep / name)
    assert json.loads((rep / "run.json").read_text())["run"]["id"] == run["id"]

    # The server's HTML report, to a file and into a directory (runID-report.html).
    html = tmp_path / "r.html"
    p = run_cli(server, "report", run["id"], "-o", html)
    assert f"wrote {html}" in p.stdout
    page = html.read_text(encoding="utf-8")
    assert page.startswith("<!DOCTYPE html>") and f"Test report: run {run['id']}," in page
    assert 'id="plot-accel"' in page and "<script" not in page
    run_cli(server, "report", run["id"], "--out", tmp_path)
    assert (tmp_path / f"run{run['id']}-report.html").read_text(encoding="utf-8") == page
    p = run_cli(server, "report", 99999, "-o", tmp_path / "x.html", check=False)
    assert p.returncode == 1 and "404" in p.stderr and not (tmp_path / "x.html").exists()

    lines = run_cli(server, "runs", "list", "--spec", run["spec_id"]).stdout
    assert f"{run['id']:>4}  spec" in lines and "RMS error" in lines


def test_identification_report_and_export(server, approved_ident, tmp_path):
    rep = tmp_path / "ident"
    run_cli(server, "report-identification", approved_ident.id, "--out", rep)
    for name in ("af.png", "frf.png", "if.png", "coherence.png"):
        assert_png(rep / name)
    uff_path = tmp_path / "x.uff"
    run_cli(server, "export-frf", approved_ident.id, "--format", "uff58", "--out", uff_path)
    ds = read_uff58(uff_path.read_text())
    frf = server.client().identification_frf(approved_ident.id)
    assert [d["n"] for d in ds] == [len(frf.freq_hz)] * 2
    vals = ds[0]["values"]
    if ds[0]["even"]:
        got = vals[0::2] + 1j * vals[1::2]
    else:
        got = vals[1::3] + 1j * vals[2::3]
    np.testing.assert_allclose(got, frf.frf, rtol=1e-11, atol=1e-300)
    p = run_cli(server, "export-frf", approved_ident.id)  # no --out: UFF on stdout (README: > ident1.uff)
    assert [d["n"] for d in read_uff58(p.stdout)] == [len(frf.freq_hz)] * 2
    csv_path = tmp_path / "x.csv"
    run_cli(server, "export-frf", approved_ident.id, "--format", "csv", "--out", csv_path,
            "--functions", "if,coherence")
    arr = np.loadtxt(csv_path, delimiter=",", skiprows=1)
    np.testing.assert_allclose(arr[:, 1] + 1j * arr[:, 2], frf.if_, rtol=1e-11)
    np.testing.assert_allclose(arr[:, 3], frf.coherence, rtol=1e-11)


def test_identify_wait_cli(server):
    settle(server.client())
    p = run_cli(server, "--json", "identify", "--blocks", "2", "--block-duration", "2", "--band", "1", "100",
                "--wait")
    ident = json.loads(p.stdout)
    assert ident["status"] == "completed" and ident["request"]["blocks"] == 2
    assert not ident["approved"]


def test_identify_auto_estimator_cli(server):
    """--estimator auto with noise: the server measures the noise floor at rest and says which
    estimator it chose and why."""
    settle(server.client())
    p = run_cli(server, "--json", "identify", "--blocks", "2", "--block-duration", "2", "--band", "1", "100",
                "--estimator", "auto", "--excitation", "flat", "--rest-duration", "0.5", "--noise", "--wait")
    ident = json.loads(p.stdout)
    assert ident["status"] == "completed", ident
    assert ident["request"]["estimator"] == "auto" and ident["request"]["rest_duration_s"] == 0.5
    q = ident["quality"]
    assert q["estimator"] in ("h1", "hv") and q["estimator_reason"]
    assert q["noise_floor"]["duration_s"] == pytest.approx(0.5, rel=0.01)
    assert q["noise_floor"]["accel_rms_m_s2"] > 0  # the simulated accelerometer's noise
    p = run_cli(server, "identifications", "list")
    assert f"estimator {q['estimator']}" in p.stdout


def test_abort_without_run_fails_cleanly(server):
    settle(server.client())
    p = run_cli(server, "abort", check=False)
    assert p.returncode == 1 and "no run in progress" in p.stderr


def test_abort_a_running_run(server, approved_ident, short_spec):
    c = server.client()
    settle(c)
    long_spec = c.create_spec(dict(SHORT_SPEC, name="pytest-abort", reference=dict(SHORT_SPEC["reference"],
                                                                                     duration_s=10)))
    run = c.start_run(long_spec.id, pace="realtime")
    deadline = time.monotonic() + 20
    while c.get_run(run.id).status != "running" and time.monotonic() < deadline:
        time.sleep(0.05)
    p = run_cli(server, "abort")
    assert f"run {run.id}" in p.stdout
    final = c.wait(run, 60)
    assert final.status == "aborted" and final["abort_reason"] == "operator"
    settle(c)


def test_watch_shows_a_run(server, approved_ident, short_spec):
    settle(server.client())
    env = dict(server.env(), PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, "-m", "shakelab", "--url", server.url, "watch", "--until-idle",
                             "--min-frames", "5", "--idle-timeout", "30"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env, cwd=str(PY_ROOT))
    try:
        first = proc.stdout.readline()
        assert "connected to" in first, first + proc.stderr.read()
        run = server.client().start_run(short_spec.id, pace="realtime")
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, out + err
    assert f"run {run.id}" in out and "RMS err" in out and "/ 0.500 m/s²" in out
    assert "job_started" in out and "job_finished" in out
    server.client().wait(run, 60)
