"""Issue 15 over HTTP: the two real PEER records play at full scale after `auto` conditioning,
the conditioning reports what it did and cost, and a run can take its own level."""

import math
from pathlib import Path

import pytest

from conftest import assert_problem

DATA = Path(__file__).resolve().parents[1] / "data"


def record_spec(name, conditioning=None, level_db=0):
    ref = {"kind": "record", "format": "at2", "text": (DATA / name).read_text(), "scale": 1.0}
    if conditioning is not None:
        ref["conditioning"] = conditioning
    return {"name": f"seismic {name}", "reference": ref,
            "controller": {"kind": "fl_tvc"}, "level_db": level_db}


@pytest.mark.parametrize("name", ["elcentro-1940-ns.at2", "northridge-1994-rinaldi-228.at2"])
def test_real_records_refused_as_given_and_accepted_at_full_scale_conditioned(lab, name):
    r = lab.post("/api/v1/specs", record_spec(name), role="operator")
    p = assert_problem(r, 422, "validation", "/reference")
    assert "scale it by at most" in p["detail"]
    spec = lab.create_spec(record_spec(name, {"mode": "auto"}))
    s = spec["reference_summary"]
    c = s["conditioning"]
    assert c["highpass_auto"] is True and c["highpass_fits"] is True
    assert 0.05 <= c["highpass_hz"] < 1.0
    # Inside 90 % of the stroke and velocity limits, at full scale (the record's own PGA).
    assert s["peak_displacement_m"] <= 0.9 * 0.14 + 1e-3
    assert s["peak_velocity_m_s"] <= 0.9 * 1.2 + 1e-3
    assert c["original"]["peak_displacement_m"] > 0.14
    assert abs(c["rms_accel_change_rel"]) < 0.2
    assert 0 <= c["spectrum_change_max_rel"] < 0.3
    assert spec["spec"]["reference"]["conditioning"] == {
        "mode": "auto", "baseline": "linear", "highpass_hz": "auto", "taper_s": 1.0}
    # The spec keeps the record as given: the conditioning can be redone.
    assert spec["spec"]["reference"]["text"] == (DATA / name).read_text()


def test_conditioned_record_runs_at_its_own_level(lab):
    spec = lab.create_spec(record_spec("elcentro-1940-ns.at2", {"mode": "auto"}))
    run = lab.run(spec["id"], level_db=-12)
    assert run["status"] == "completed", run
    assert run["level_db"] == -12
    assert run["request"]["level_db"] == -12
    m = run["metrics"]
    pga = spec["reference_summary"]["peak_accel_m_s2"]
    assert m["reference_peak_accel_m_s2"] == pytest.approx(pga * 10 ** (-12 / 20), rel=1e-6)
    # Conditioned records are played without the loop's fades (they rest at both ends).
    assert m["duration_s"] == pytest.approx(spec["reference_summary"]["duration_s"], abs=1e-3)


def test_run_level_beyond_the_table_is_refused_naming_the_level(lab):
    spec = lab.create_spec(record_spec("elcentro-1940-ns.at2", {"mode": "auto"}))
    r = lab.post("/api/v1/runs", {"spec_id": spec["id"], "level_db": 6}, role="operator")
    assert_problem(r, 422, "validation", "/level_db")
    r = lab.post("/api/v1/runs", {"spec_id": spec["id"], "level_db": 13}, role="operator")
    assert_problem(r, 422, "validation", "/level_db")


def test_prediction_of_a_playable_record(lab):
    spec = lab.create_spec(record_spec("elcentro-1940-ns.at2", {"mode": "auto"}))
    r = lab.get(f"/api/v1/specs/{spec['id']}/prediction", role="viewer")
    assert r.status_code == 200, r.text
    p = r.json()
    assert p["feasible"] is True, p
    for name in ("displacement", "velocity", "flow", "force", "valve_command", "pressure_high",
                 "pressure_low"):
        q = p["quantities"][name]
        assert q["limit"] != 0 and 0 < q["margin"] <= 1, (name, q)
    assert p["quantities"]["displacement"]["peak"] == pytest.approx(
        spec["reference_summary"]["peak_displacement_m"], rel=1e-6)
    assert p["max_feasible_level_db"] > 0
    assert 0 < p["tracking_error"]["rel"] < 0.2
    lower = lab.get(f"/api/v1/specs/{spec['id']}/prediction?level_db=-6").json()
    assert lower["quantities"]["displacement"]["peak"] == pytest.approx(
        p["quantities"]["displacement"]["peak"] * 10 ** (-6 / 20), rel=1e-6)
    assert_problem(lab.get(f"/api/v1/specs/{spec['id']}/prediction?level_db=abc"), 422,
                   "validation", "query.level_db")
    assert_problem(lab.get(f"/api/v1/specs/{spec['id']}/prediction?identification_id=0"), 422,
                   "validation", "query.identification_id")
    assert lab.get("/api/v1/specs/999999/prediction").status_code == 404


def test_prediction_refuses_what_the_table_cannot_do_and_names_why(lab):
    # 6 Hz at 40 m/s^2: inside the stroke (28 mm), velocity (1.06 m/s) and the actuator's
    # acceleration limit that spec creation checks, but with the building on the table the
    # identified IF asks for about 5.6 times supply pressure x area (165 kN) of force, and the
    # valve cannot pass the flow at that pressure drop.
    dt, n = 0.001, 4000
    a = [40.0 * math.sin(2 * math.pi * 6 * i * dt) for i in range(n + 1)]
    spec = lab.create_spec({"name": "too strong",
                            "reference": {"kind": "record", "dt_s": dt, "accel_m_s2": a,
                                          "conditioning": {"mode": "auto", "highpass_hz": 1.0}},
                            "controller": {"kind": "fl_tvc"}})
    p = lab.get(f"/api/v1/specs/{spec['id']}/prediction").json()
    assert p["feasible"] is False, p
    assert p["limiting"] in ("force", "valve_command", "flow"), p
    q = p["quantities"][p["limiting"]]
    # A flow with no pressure drop left at its worst instant has no margin at all: null with the
    # reason, never a made-up large negative number (it was -999999, "-99999900 %").
    if q["margin"] is None:
        assert p["limiting"] == "flow" and q["limit"] == 0 and "no capacity left" in q["reason"], q
    else:
        assert q["margin"] < 0 and "reason" not in q, q
    assert p["max_feasible_level_db"] < -3
    r = lab.post("/api/v1/runs", {"spec_id": spec["id"]}, role="operator")
    prob = assert_problem(r, 422, "validation", "/level_db")
    assert p["limiting"] in prob["detail"] and "largest feasible level" in prob["detail"]
    assert "99999" not in prob["detail"], prob["detail"]
    assert lab.get("/api/v1/table").json()["state"] == "idle"


def test_pre_runs_are_archived_runs_that_refine_the_full_level_one(lab):
    spec = lab.create_spec(record_spec("elcentro-1940-ns.at2", {"mode": "auto"}))
    bad = lab.post("/api/v1/runs", {"spec_id": spec["id"], "pre_runs": [{"level_db": 0}]},
                   role="operator")
    assert_problem(bad, 422, "validation", "/pre_runs/0/level_db")
    run = lab.run(spec["id"], pre_runs=[{"level_db": -12}, {"level_db": -6}])
    assert run["status"] == "completed", run
    pre = run["metrics"]["pre_runs"]
    assert [p["level_db"] for p in pre] == [-12, -6]
    for p in pre:
        child = lab.get(f"/api/v1/runs/{p['run_id']}").json()
        assert child["parent_run_id"] == run["id"] and child["status"] == "completed"
        assert child["level_db"] == p["level_db"]
        assert p["refinement"]["correction_rms_n_s"] > 0
    assert run["parent_run_id"] is None
    # One run at full level: the pre-runs played the reference 12 and 6 dB down.
    child = lab.get(f"/api/v1/runs/{pre[0]['run_id']}").json()
    assert child["metrics"]["reference_peak_accel_m_s2"] == pytest.approx(
        run["metrics"]["reference_peak_accel_m_s2"] * 10 ** (-12 / 20), rel=1e-6)


def test_response_spectrum_and_psd_feed_the_one_verdict(lab):
    # The same run judged twice: within the usual -10 %/+30 % band it passes; a band no real
    # table meets (+/-0.01 %) fails, and the reason names the spectra.
    def spec_with(lower, upper):
        body = record_spec("elcentro-1940-ns.at2", {"mode": "auto"})
        body["name"] = f"rs {lower} {upper}"
        body["acceptance"] = {
            "response_spectrum": {"damping_ratio": 0.05, "band_hz": [1, 33],
                                  "lower_tolerance": lower, "upper_tolerance": upper,
                                  "required": "reference"},
            "psd": {"band_hz": [1, 20], "tolerance_db": 3, "resolution_hz": 0.5}}
        return lab.create_spec(body)

    ok = lab.run(spec_with(-0.10, 0.30)["id"], level_db=-12)
    m = ok["metrics"]
    assert ok["status"] == "completed", ok
    rs = m["response_spectrum"]
    assert 0.9 <= rs["ratio_min"] <= rs["ratio_max"] <= 1.3 and rs["passed"] is True
    assert m["psd"]["passed"] is True and abs(m["psd"]["worst_db"]) <= 3
    assert m["acceptance_passed"] is True and m["acceptance"] == {"passed": True, "reasons": []}
    # Simulated: the error against the table's true acceleration is reported too.
    assert 0 < m["accel_error_rms_true_m_s2"] <= m["accel_error_rms_m_s2"] * 1.5

    tight = lab.run(spec_with(-1e-4, 1e-4)["id"], level_db=-12)
    m = tight["metrics"]
    assert tight["status"] == "completed"
    assert m["response_spectrum"]["passed"] is False
    assert m["acceptance_passed"] is False
    assert any(r.startswith("TRS/RRS ") for r in m["acceptance"]["reasons"]), m["acceptance"]
