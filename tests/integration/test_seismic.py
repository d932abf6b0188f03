"""Issue 15 over HTTP: the two real PEER records play at full scale after `auto` conditioning,
the conditioning reports what it did and cost, and a run can take its own level."""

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
