"""The example scripts against the real server: campaign ladder (stop rule, rerun skipping) and
the earthquake record test."""

import json
import subprocess
import sys

import pytest

from conftest import PY_ROOT, SHORT_SPEC, settle

EX = PY_ROOT / "examples"


def run_example(server, script, *args, timeout=600):
    return subprocess.run([sys.executable, str(EX / script), "--url", server.url, "-q", *map(str, args)],
                          capture_output=True, text=True, env=server.env(), timeout=timeout, cwd=str(PY_ROOT))


def test_campaign_ladder_then_rerun_skips(server, approved_ident, tmp_path):
    settle(server.client())
    spec = tmp_path / "spec.json"
    spec.write_text(json.dumps(dict(SHORT_SPEC, name="pytest-campaign")))
    out = tmp_path / "campaign"
    p = run_example(server, "campaign.py", "--spec", spec, "--levels", "-12", "-6", "--out", out)
    summary = json.loads((out / "summary.json").read_text())
    rows = summary["rows"]
    assert p.returncode in (0, 3), p.stderr + p.stdout
    assert summary["identification_id"] == approved_ident.id  # reused, not re-identified
    assert [r["level_db"] for r in rows][0] == -12
    for r in rows:
        assert r["passed"] == (r["status"] == "completed" and r["rms_error_m_s2"] <= r["threshold_m_s2"])
    assert (p.returncode == 0) == all(r["passed"] for r in rows)
    assert len(rows) == (2 if rows[0]["passed"] else 1)  # the ladder stops at the first failure
    assert "level dB" in p.stdout and (out / "summary.md").exists() and (out / "summary.csv").exists()
    assert (out / f"identification-{approved_ident.id}" / "frf.png").exists()
    assert (out / f"run-{rows[0]['run_id']}_level-12dB" / "accel.png").exists()

    c = server.client()
    before = c.list_runs()["total"]
    p2 = run_example(server, "campaign.py", "--spec", spec, "--levels", "-12", "-6", "--out", out, "--no-report")
    rows2 = json.loads((out / "summary.json").read_text())["rows"]
    completed = [r for r in rows if r["status"] == "completed"]
    assert c.list_runs()["total"] - before == len(rows) - len(completed)  # only non-completed are redone
    for r in completed:
        match = [x for x in rows2 if x["level_db"] == r["level_db"]][0]
        assert match["run_id"] == r["run_id"] and match["origin"] == "archived"
    assert "skipped" in p2.stdout


def test_campaign_stops_when_rms_exceeds_acceptance(server, approved_ident, tmp_path):
    settle(server.client())
    spec = tmp_path / "strict.json"
    strict = dict(SHORT_SPEC, name="pytest-campaign-strict",
                  acceptance={"accel_error_rms_m_s2": 1e-6, "abort_accel_error_rms_m_s2": 3.0})
    spec.write_text(json.dumps(strict))
    out = tmp_path / "strict"
    p = run_example(server, "campaign.py", "--spec", spec, "--levels", "-12", "-6", "-3", "0", "--out", out,
                    "--no-report")
    assert p.returncode == 3, p.stdout + p.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert len(summary["rows"]) == 1 and summary["rows"][0]["level_db"] == -12
    assert "stopped at -12 dB" in summary["stopped"] and "> acceptance" in summary["stopped"]


def test_earthquake_synthetic_record(server, approved_ident, tmp_path):
    settle(server.client())
    out = tmp_path / "eq"
    p = run_example(server, "earthquake.py", "--synthetic", "--duration", "3", "--pga-g", "0.05", "--out", out)
    assert p.returncode in (0, 3), p.stdout + p.stderr
    assert (out / "synthetic-s1.at2").exists()
    run_dirs = list(out.glob("run-*"))
    assert len(run_dirs) == 1 and (run_dirs[0] / "error_time.png").exists()
    run = json.loads((run_dirs[0] / "run.json").read_text())
    assert run["spec"]["spec"]["reference"]["kind"] == "record"
    # the server's peak is the record's peak (0.05 g) after its own conditioning
    assert run["spec"]["reference_summary"]["peak_accel_m_s2"] == pytest.approx(0.05 * 9.80665, rel=0.15)


def test_earthquake_record_beyond_the_table_is_refused_then_scaled(server, approved_ident, tmp_path):
    at2 = [p for p in (PY_ROOT.parents[1] / "tests" / "data" / "northridge-1994-rinaldi-228.at2",
                       PY_ROOT.parents[2] / "shared" / "data" / "northridge-1994-rinaldi-228.at2")
           if p.exists()]
    if not at2:
        pytest.skip("Rinaldi record not available")
    settle(server.client())
    out = tmp_path / "rinaldi"
    p = run_example(server, "earthquake.py", "--at2", at2[0], "--scale", "1", "--auto-scale", "--out", out)
    assert "server refused scale 1" in p.stdout, p.stdout + p.stderr  # 0.39 m > the ±0.15 m stroke
    assert p.returncode in (0, 3), p.stdout + p.stderr
    assert list(out.glob("run-*/accel.png"))
