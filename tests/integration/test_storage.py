"""The archive seen from outside: crash recovery after SIGKILL, integrity, the audit log."""

import time

from conftest import Server, random_spec


def test_interrupted_run_after_a_crash(tmp_path):
    s = Server(tmp_path / "data").start()
    try:
        s.identify()
        spec = s.create_spec(random_spec(name="long", duration_s=30.0))
        run = s.run(spec["id"], wait=False, pace="realtime")
        s.wait_status(f"/api/v1/runs/{run['id']}", {"running"})
        time.sleep(0.3)
        s.crash()

        # The database was left by a killed process; it opens and recovers on restart.
        s.start()
        got = s.get(f"/api/v1/runs/{run['id']}").json()
        assert got["status"] == "interrupted", got
        assert "server stopped" in got["error"], got
        assert got["finished_at"] is not None
        t = s.get("/api/v1/table").json()
        assert t["state"] == "idle" and t["current_job"] is None
        # Nothing resumes by itself: still interrupted a moment later.
        time.sleep(0.3)
        assert s.get(f"/api/v1/runs/{run['id']}").json()["status"] == "interrupted"
        # The approved identification survived the crash and a new run works.
        assert t["approved_identification_id"] is not None
        short = s.create_spec(random_spec(name="after", duration_s=1.0))
        assert s.run(short["id"])["status"] == "completed"
        with s.db() as db:
            assert db.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
            assert db.execute("PRAGMA foreign_key_check").fetchall() == []
            assert db.execute("PRAGMA user_version").fetchone()[0] >= 1
            # No partial record: the interrupted run has no signals archived.
            n = db.execute("SELECT count(*) FROM run_signals WHERE run_id = ?",
                           (run["id"],)).fetchone()[0]
            assert n == 0
    finally:
        s.stop()


def test_audit_log_records_state_changes(make_server):
    s = make_server()
    spec = s.create_spec(random_spec(name="audited"))
    r = s.post("/api/v1/specs", {"name": "bad"}, role="operator")
    assert r.status_code == 422
    s.delete(f"/api/v1/specs/{spec['id']}", role="operator")
    s.get("/api/v1/specs")
    with s.db() as db:
        rows = db.execute("SELECT actor, role, action, target, outcome FROM audit_log").fetchall()
    api_rows = [row for row in rows if " /api/" in row[2]]  # not the CLI's token create
    assert sorted(row[4] for row in api_rows) == [201, 204, 422], rows
    assert {row[1] for row in api_rows} == {"operator"}, rows
    assert {row[0] for row in api_rows} == {"test-operator"}, rows
    deleted = [row for row in api_rows if row[4] == 204]
    assert deleted[0][2].startswith("DELETE") and str(spec["id"]) in deleted[0][3], rows
    # The refused create is audited too, and reads are not audited at all.
    assert not any(row[2].startswith("GET") for row in rows), rows
    with s.db() as db:
        at = db.execute("SELECT at FROM audit_log WHERE outcome = 422").fetchone()[0]
    assert at.endswith("Z") and "T" in at
