"""Issue 12 over the real server: an aborted run never passes; a shutdown during a run is an
interruption, not an operator abort; a finished job frees the table at once (no 409 race)."""

import signal
import time

from conftest import SMALL_IDENT, random_spec


def test_an_aborted_run_never_passes(make_server):
    s = make_server()
    s.identify()
    # Tracking error ~0.04 m/s^2 against an acceptance of 0.5: it would pass had it completed.
    spec = s.create_spec(random_spec(name="long", duration_s=30.0))
    run = s.run(spec["id"], wait=False, pace="realtime")
    s.wait_status(f"/api/v1/runs/{run['id']}", {"running"})
    time.sleep(0.5)
    assert s.post(f"/api/v1/runs/{run['id']}/abort", role="operator").status_code == 202
    done = s.wait_status(f"/api/v1/runs/{run['id']}", {"aborted", "completed", "failed"})
    assert done["status"] == "aborted", done
    m = done["metrics"]
    assert m["acceptance_passed"] is False
    assert m["acceptance"]["passed"] is False
    [why] = m["acceptance"]["reasons"]
    assert why.startswith("aborted at ") and why.endswith(" s of 30 s by operator"), why
    # The stop is in the figures: it began at the abort, lasted, and kept the valve off its limit.
    stop = m["stop"]
    assert stop["reason"] == "operator"
    assert abs(stop["started_s"] - done["abort_time_s"]) < 0.5
    # A realtime-paced stop on a shared machine may see a late cycle or two at the limit; what
    # the specimen feels is the peak acceleration below.
    assert stop["duration_s"] > 0 and stop["valve_saturated_s"] <= 0.0005
    assert stop["peak_stop_accel_m_s2"] <= 5.0  # interlocks.stop_accel_limit_m_s2
    assert m["record"]["duration_s"] > m["duration_s"]
    # The run list says the same.
    listed = [r for r in s.get("/api/v1/runs").json()["items"] if r["id"] == run["id"]][0]
    assert listed["metrics"]["acceptance_passed"] is False


def test_shutdown_during_a_run_records_interrupted_and_exits_within_5_s(make_server):
    s = make_server()
    s.identify()
    spec = s.create_spec(random_spec(name="long", duration_s=30.0))
    run = s.run(spec["id"], wait=False, pace="realtime")
    s.wait_status(f"/api/v1/runs/{run['id']}", {"running"})
    time.sleep(0.5)
    t0 = time.monotonic()
    s.proc.send_signal(signal.SIGTERM)
    s.proc.wait(timeout=10)
    took = time.monotonic() - t0
    assert took < 5.0, f"the server took {took:.2f} s to exit"
    s.log.close()
    s.proc = None
    with s.db() as db:
        status, reason, detail, error, metrics = db.execute(
            "SELECT status, abort_reason, abort_detail, error, metrics FROM runs WHERE id = ?",
            (run["id"],)).fetchone()
    assert status == "interrupted", (status, reason, detail, error)
    assert reason == "shutdown"
    assert "shut down" in detail and "shut down" in error
    assert '"acceptance_passed":false' in metrics.replace(" ", "")
    # Restarted, the server shows it the same way (start-up recovery leaves it alone).
    s.start()
    r = s.get(f"/api/v1/runs/{run['id']}").json()
    assert r["status"] == "interrupted" and r["abort_reason"] == "shutdown"
    assert r["metrics"]["acceptance"]["reasons"][0].startswith("interrupted at ")
    assert "by the server's shutdown" in r["metrics"]["acceptance"]["reasons"][0]


def test_a_finished_run_frees_the_table_at_once_100_times(make_server):
    # Before issue 12 about one POST in four right after GET said "completed" got 409 "busy".
    s = make_server()
    s.identify()
    spec = s.create_spec(random_spec(name="tiny", duration_s=0.5))
    body = {"spec_id": spec["id"], "simulation": {"noise": False, "seed": 1}}
    refused = []
    r = s.post("/api/v1/runs", body, role="operator")
    for i in range(100):
        assert r.status_code == 202, (i, r.text)
        path = f"/api/v1/runs/{r.json()['id']}"
        while True:
            j = s.get(path).json()
            if j["status"] not in ("queued", "running"):
                break
        assert j["status"] == "completed", j
        r = s.post("/api/v1/runs", body, role="operator")  # at once, no sleep
        if r.status_code == 409:
            refused.append((i, r.json().get("detail")))
            break
    assert not refused, refused
    s.wait_status(f"/api/v1/runs/{r.json()['id']}", {"completed"})


def test_operator_aborts_an_identification(make_server):
    s = make_server()
    body = dict(SMALL_IDENT, blocks=8, block_duration_s=10)  # ~80 s of plant time
    r = s.post("/api/v1/identifications", body, role="operator")
    assert r.status_code == 202, r.text
    path = f"/api/v1/identifications/{r.json()['id']}"
    s.wait_status(path, {"running"})
    assert s.post(path + "/abort", role="viewer").status_code == 403
    a = s.post(path + "/abort", role="operator")
    assert a.status_code == 202, a.text
    done = s.wait_status(path, {"completed", "aborted", "failed", "interrupted"})
    assert done["status"] == "aborted", done
    assert done["error"].startswith("aborted by operator at "), done
    assert done["hydraulic_parameters"] is None and not done["approved"]
    # Nothing half-written: no spectra; the table is idle (an abort is no fault) and usable.
    assert s.get(path + "/frf").status_code in (404, 409)
    assert s.wait_table({"idle", "fault"})["state"] == "idle"
    assert s.post(path + "/abort", role="operator").status_code == 409
    s.identify()


def test_a_noise_free_run_of_a_tiny_reference_completes(make_server):
    # Noise-free sensors of a table that barely moves repeat their readings bit for bit: the
    # frozen-sensor interlock is exempt there (it trips only where a real quiet sensor cannot).
    s = make_server()
    s.identify()
    spec = s.create_spec(random_spec(name="whisper", duration_s=1.0, peak=1e-300))
    run = s.run(spec["id"])
    assert run["status"] == "completed", run
    assert run["abort_reason"] is None
    assert s.get("/api/v1/table").json()["state"] == "idle"
