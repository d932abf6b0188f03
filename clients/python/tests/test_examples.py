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
    c = server.client()
    for r in rows:  # the server's verdict, and the conditions it ran under
        run = c.get_run(r["run_id"])
        assert r["passed"] == (run.status == "completed" and run["metrics"]["acceptance_passed"] is True)
        assert r["verdict"] == ("PASS" if r["passed"] else ("FAIL" if run.status == "completed" else "INCOMPLETE"))
        assert (r["identification_id"], r["noise"], r["seed"]) == (approved_ident.id, False, 1)
    assert (p.returncode == 0) == all(r["passed"] for r in rows)
    assert len(rows) == (2 if rows[0]["passed"] else 1)  # the ladder stops at the first failure
    assert "level dB" in p.stdout and (out / "summary.md").exists() and (out / "summary.csv").exists()
    assert (out / f"identification-{approved_ident.id}" / "frf.png").exists()
    assert (out / f"run-{rows[0]['run_id']}_level-12dB" / "accel.png").exists()

    before = c.list_runs()["total"]
    p2 = run_example(server, "campaign.py", "--spec", spec, "--levels", "-12", "-6", "--out", out, "--no-report")
    rows2 = json.loads((out / "summary.json").read_text())["rows"]
    completed = [r for r in rows if r["status"] == "completed"]
    assert c.list_runs()["total"] - before == len(rows) - len(completed)  # only non-completed are redone
    for r in completed:
        match = [x for x in rows2 if x["level_db"] == r["level_db"]][0]
        assert match["run_id"] == r["run_id"] and match["origin"] == "archived"
    assert "skipped" in p2.stdout

    # Other conditions are another test: a different seed runs again, and so does --force.
    before = c.list_runs()["total"]
    # (--estimator auto, the server's default, is accepted; the approved identification is reused)
    p3 = run_example(server, "campaign.py", "--spec", spec, "--levels", "-12", "--seed", "2", "--out", out,
                     "--no-report", "--estimator", "auto", "--excitation", "shaped")
    rows3 = json.loads((out / "summary.json").read_text())["rows"]
    assert p3.returncode in (0, 3), p3.stdout + p3.stderr
    assert rows3[0]["origin"] == "new" and rows3[0]["seed"] == 2 and rows3[0]["run_id"] != rows[0]["run_id"]
    p4 = run_example(server, "campaign.py", "--spec", spec, "--levels", "-12", "--force", "--out", out,
                     "--no-report")
    rows4 = json.loads((out / "summary.json").read_text())["rows"]
    assert p4.returncode in (0, 3), p4.stdout + p4.stderr
    assert rows4[0]["origin"] == "new" and rows4[0]["run_id"] not in (rows[0]["run_id"], rows3[0]["run_id"])
    assert c.list_runs()["total"] - before == 2


def test_campaign_summarises_the_levels_done_when_a_later_level_is_refused(server, approved_ident, tmp_path):
    settle(server.client())
    spec = tmp_path / "loud.json"
    # 30 m/s^2 at +12 dB is 119 m/s^2, beyond what the actuator can give the table: the server
    # refuses that level's spec (422) after the -12 dB level has run.
    loud = dict(SHORT_SPEC, name="pytest-campaign-loud",
                reference=dict(SHORT_SPEC["reference"], peak_accel_m_s2=30.0),
                acceptance={"abort_accel_error_rms_m_s2": 30.0})
    spec.write_text(json.dumps(loud))
    out = tmp_path / "loud"
    p = run_example(server, "campaign.py", "--spec", spec, "--levels", "-12", "12", "--out", out, "--no-report")
    assert p.returncode == 3, p.stdout + p.stderr
    summary = json.loads((out / "summary.json").read_text())
    rows = summary["rows"]
    assert [r["level_db"] for r in rows] == [-12, 12]
    assert rows[0]["status"] == "completed" and rows[0]["passed"]
    assert rows[1]["status"] == "refused" and rows[1]["verdict"] == "REFUSED" and not rows[1]["passed"]
    assert "stopped at +12 dB: the server refused it (422" in summary["stopped"]
    assert f"levels that passed: -12 dB (run {rows[0]['run_id']})" in p.stdout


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
    assert "stopped at -12 dB" in summary["stopped"] and "FAIL" in summary["stopped"]
    assert summary["rows"][0]["verdict"] == "FAIL" and "accel" in summary["rows"][0]["why"]


def test_earthquake_synthetic_record(server, approved_ident, tmp_path):
    settle(server.client())
    out = tmp_path / "eq"
    p = run_example(server, "earthquake.py", "--synthetic", "--duration", "3", "--pga-g", "0.05",
                    "--pre-runs", "--out", out)
    assert p.returncode in (0, 3), p.stdout + p.stderr
    assert (out / "synthetic-s1.at2").exists()
    assert "conditioned with a" in p.stdout and "TRS/RRS" in p.stdout, p.stdout
    runs = list(out.glob("run-*.json"))
    assert len(runs) == 1, list(out.iterdir())
    run = json.loads(runs[0].read_text())
    # the full-level run's report and each pre-run's
    reports = sorted(out.glob("run-*-report.html"))
    assert len(reports) == 1 + len(run["run"]["metrics"].get("pre_runs", []))
    page = (out / f"run-{run['run']['id']}-report.html").read_text(encoding="utf-8")
    assert 'id="plot-trs"' in page and 'id="verdict-word"' in page
    assert run["spec"]["spec"]["reference"]["kind"] == "record"
    assert run["spec"]["spec"]["reference"]["conditioning"]["mode"] == "auto"
    # the server's peak is the record's peak (0.05 g) after its own conditioning
    assert run["spec"]["reference_summary"]["peak_accel_m_s2"] == pytest.approx(0.05 * 9.80665, rel=0.15)


def test_earthquake_real_record_plays_at_full_scale_conditioned(server, approved_ident, tmp_path):
    at2 = [p for p in (PY_ROOT.parents[1] / "tests" / "data" / "northridge-1994-rinaldi-228.at2",
                       PY_ROOT.parents[2] / "shared" / "data" / "northridge-1994-rinaldi-228.at2")
           if p.exists()]
    if not at2:
        pytest.skip("Rinaldi record not available")
    settle(server.client())
    out = tmp_path / "rinaldi"
    p = run_example(server, "earthquake.py", "--at2", at2[0], "--pre-runs", "--out", out)
    assert "the server refused" not in p.stdout, p.stdout + p.stderr  # 0.39 m as recorded
    assert "completed" in p.stdout, p.stdout + p.stderr
    assert p.returncode in (0, 3), p.stdout + p.stderr
    assert list(out.glob("run-*-report.html")), list(out.iterdir())
