"""A classical spec through the service: the engine's multi-pass plan (engine/jobs/plan) on the
running loop. Each pass is archived in the run's metrics; the method (Section 4.2) must bring the
error down pass after pass, and its first pass must be exactly a one-iteration run of the same
spec (both start from the drive IF x a_ref), so the passes really follow one another."""

import pytest

from conftest import random_spec


def classical(iterations, name):
    return random_spec(name=name, duration_s=1.5, peak=4.0, seed=7, band=(2.0, 30.0),
                       acceptance=2.0, abort=20.0, level_db=-6.0,
                       controller={"kind": "classical", "iterations": iterations, "gain": 0.5})


@pytest.fixture(scope="module")
def classical_runs(lab):
    four = lab.create_spec(classical(4, "classical-4"))
    one = lab.create_spec(classical(1, "classical-1"))
    return lab.run(four["id"]), lab.run(one["id"]), lab.run(four["id"])


def test_classical_iterations_run_and_reduce_the_error(classical_runs):
    run, _, _ = classical_runs
    assert run["status"] == "completed", run
    its = run["metrics"]["iterations"]
    assert [i["iteration"] for i in its] == [1, 2, 3, 4]
    assert all(i["status"] == "completed" for i in its)
    rms = [i["accel_error_rms_m_s2"] for i in its]
    # The run's figures are its last pass's.
    assert run["metrics"]["accel_error_rms_m_s2"] == rms[-1]
    # d(n+1) = d(n) + k IF (a_ref - a(n)) with k = 0.5 on a noise-free plant identified from the
    # same plant: the error falls by a clear margin and never grows.
    assert rms[-1] < 0.7 * rms[0], rms
    assert all(b <= a * 1.001 for a, b in zip(rms, rms[1:])), rms


def test_first_pass_is_a_single_iteration_run(classical_runs):
    four, one, _ = classical_runs
    assert one["status"] == "completed", one
    assert "iterations" not in one["metrics"]
    assert one["metrics"]["accel_error_rms_m_s2"] == \
        four["metrics"]["iterations"][0]["accel_error_rms_m_s2"]


def test_classical_runs_are_reproducible(classical_runs):
    a, _, b = classical_runs
    assert a["id"] != b["id"]
    assert a["metrics"]["iterations"] == b["metrics"]["iterations"]
