"""Issue 19 over HTTP with the defaults: an identification measures the noise floor at rest and
says which estimator `auto` chose and why; a run reports its error against the reference as
given as well as against the reference as played; a reference that does not rest at its ends
is faded rest-to-rest and the verdict judges the error against the one the user gave."""

import math
from pathlib import Path

import pytest

from conftest import random_spec


def test_auto_estimator_reads_the_noise_floor(make_server):
    s = make_server()
    noisy = s.identify({"blocks": 4, "block_duration_s": 5, "rest_duration_s": 1,
                        "simulation": {"noise": True, "seed": 1}}, approve=False)
    q = noisy["quality"]
    assert noisy["request"]["estimator"] == "auto"
    assert q["estimator"] == "hv", q["estimator_reason"]  # the force channel's noise biases H1
    assert q["estimator_reason"]
    floor = q["noise_floor"]
    # At least the simulated accelerometer's own noise, 2.8 mV x 9.81 (m/s^2)/V = 0.0275 m/s^2
    # rms (measured 0.038 on seed 1: the table at rest is not perfectly still).
    assert 0.9 * 0.0275 <= floor["accel_rms_m_s2"] < 0.1, floor
    clean = s.identify({"blocks": 4, "block_duration_s": 5, "rest_duration_s": 1,
                        "simulation": {"noise": False, "seed": 1}}, approve=False)
    assert clean["quality"]["estimator"] == "h1", clean["quality"]["estimator_reason"]


def test_runs_report_the_reference_as_given_and_as_played(lab):
    # The Hann-windowed random reference rests at both ends: played as given.
    run = lab.run(lab.create_spec(random_spec(name="rests"))["id"])
    m = run["metrics"]
    assert run["status"] == "completed"
    assert m["reference_as_given"] is True, m["reference_reason"]
    assert m["accel_error_rms_given_m_s2"] == m["accel_error_rms_m_s2"]
    assert m["reference_difference_rms_m_s2"] == 0
    # A sine that starts and ends at full speed is faded rest-to-rest: the played reference
    # differs from the given one, and the verdict judges the worse of the two errors.
    dt, n = 0.001, 2001
    a = [5.0 * math.cos(2 * math.pi * 2.0 * i * dt) for i in range(n)]
    spec = lab.create_spec({"name": "moving ends",
                            "reference": {"kind": "record", "dt_s": dt, "accel_m_s2": a},
                            "controller": {"kind": "fl_tvc"},
                            "acceptance": {"accel_error_rms_m_s2": 0.5}})
    run = lab.run(spec["id"])
    m = run["metrics"]
    assert run["status"] == "completed", run
    assert m["reference_as_given"] is False and "faded rest-to-rest" in m["reference_reason"]
    assert m["reference_difference_rms_m_s2"] > 0.1
    assert m["accel_error_rms_given_m_s2"] > m["accel_error_rms_m_s2"]
    assert m["accel_error_rms_given_m_s2"] > 0.5 and m["acceptance_passed"] is False
    assert any("against the reference as given" in r for r in m["acceptance"]["reasons"]), m


def test_a_conditioned_record_is_reported_against_the_record_as_given(lab):
    # Issue 15's conditioning changes the record (here El Centro, about 8 % of its rms): the run
    # reports its error against the record before the conditioning (the user's), against the
    # record as conditioned (what was asked to be played; it rests at both ends, so it is the
    # played one) and the difference between the two references.
    text = (Path(__file__).resolve().parents[1] / "data" / "elcentro-1940-ns.at2").read_text()
    spec = lab.create_spec({"name": "el centro conditioned",
                            "reference": {"kind": "record", "format": "at2", "text": text,
                                          "scale": 1.0, "conditioning": {"mode": "auto"}},
                            "controller": {"kind": "fl_tvc"}, "level_db": -12})
    run = lab.run(spec["id"])
    m = run["metrics"]
    assert run["status"] == "completed", run
    assert m["reference_as_given"] is False
    assert m["reference_reason"].startswith("conditioned as the spec asks"), m["reference_reason"]
    assert "played as given" in m["reference_reason"]
    assert m["accel_error_rms_conditioned_m_s2"] == m["accel_error_rms_m_s2"]
    d, e, g = (m["reference_difference_rms_m_s2"], m["accel_error_rms_m_s2"],
               m["accel_error_rms_given_m_s2"])
    assert d > 2 * e  # the conditioning changed the record more than the table misses it
    # rms(e + d) over the same samples lies within rms(d) -/+ rms(e) (Minkowski).
    assert d - e - 1e-9 <= g <= d + e + 1e-9, m
    assert m["accel_error_rms_given_true_m_s2"] is not None  # simulated: the truth as well
    assert m["accel_error_rms_given_true_m_s2"] == pytest.approx(g, rel=0.3)
