"""Operator abort and the RMS-error interlock, through the table's states."""

from conftest import assert_problem, random_spec


def test_operator_abort_of_a_realtime_run(make_server):
    s = make_server()
    s.identify()
    spec = s.create_spec(random_spec(name="long", duration_s=30.0))
    run = s.run(spec["id"], wait=False, pace="realtime")
    s.wait_status(f"/api/v1/runs/{run['id']}", {"running"})
    assert s.get("/api/v1/table").json()["state"] == "running"
    r = s.post(f"/api/v1/runs/{run['id']}/abort", role="operator")
    assert r.status_code == 202, r.text
    done = s.wait_status(f"/api/v1/runs/{run['id']}", {"aborted", "completed", "failed"})
    assert done["status"] == "aborted"
    assert done["abort_reason"] == "operator"
    assert 0 <= done["abort_time_s"] < 30.0
    t = s.wait_table({"idle", "fault"})
    assert t["state"] == "idle" and t["current_job"] is None and t["fault"] is None
    # A finished run cannot be aborted again.
    assert_problem(s.post(f"/api/v1/runs/{run['id']}/abort", role="operator"), 409, "conflict")
    # Its signals are archived up to the abort.
    sig = s.get(f"/api/v1/runs/{run['id']}/signals", params={"names": "a"}).json()
    assert 0 < len(sig["signals"]["a"]) < 30.0 / 1e-4


def test_rms_error_interlock_faults_the_table_until_reset(make_server):
    s = make_server()
    s.identify()
    # The tracking error of this run is about 0.04 m/s^2 (see test_workflow); an abort threshold
    # of 1e-4 m/s^2 trips the sliding-window RMS interlock.
    tiny = s.create_spec(random_spec(name="tiny-abort", duration_s=2.0, acceptance=1e-4,
                                     abort=1e-4))
    run = s.run(tiny["id"])
    assert run["status"] == "aborted", run
    assert run["abort_reason"] == "rms_error"
    t = s.get("/api/v1/table").json()
    assert t["state"] == "fault"
    assert t["fault"]["reason"] == "rms_error"

    ok = s.create_spec(random_spec(name="fine", duration_s=1.0))
    runs_before = s.get("/api/v1/runs").json()["total"]
    assert_problem(s.post("/api/v1/runs", {"spec_id": ok["id"]}, role="operator"), 409,
                   "conflict")
    assert s.get("/api/v1/runs").json()["total"] == runs_before
    # Reset needs the operator role.
    assert_problem(s.post("/api/v1/table/reset", role="viewer"), 403, "forbidden")
    assert s.get("/api/v1/table").json()["state"] == "fault"

    r = s.post("/api/v1/table/reset", role="operator")
    assert r.status_code == 200, r.text
    assert r.json()["state"] == "idle"
    assert s.get("/api/v1/table").json()["fault"] is None
    assert s.run(ok["id"])["status"] == "completed"
