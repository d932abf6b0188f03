"""Token lifecycle over HTTP and the CLI: list, last use, revoke, and what must never leak."""

import subprocess

from conftest import binary


def tokens_of(s, role="engineer"):
    r = s.get("/api/v1/tokens", role=role)
    assert r.status_code == 200, r.text
    return {t["name"]: t for t in r.json()["items"]}


def test_engineer_lists_tokens_without_their_values(make_server):
    s = make_server()
    operator = s.token("operator")
    listed = tokens_of(s)
    assert set(listed) == {"engineer (first start)", "test-operator"}
    eng = listed["engineer (first start)"]
    assert eng["role"] == "engineer" and eng["active"] and eng["revoked_at"] is None
    assert eng["created_at"].endswith("Z")
    # The engineer has just used its token; the operator has not used its token yet.
    assert eng["last_used_at"] is not None and eng["last_used_at"].endswith("Z")
    assert listed["test-operator"]["last_used_at"] is None
    body = s.get("/api/v1/tokens").text
    for secret in (s.tokens["engineer"], operator, operator[4:]):
        assert secret not in body
    assert "hash" not in body
    # Hashes are not shown either: none of the 64-hex strings of the archive is in the answer.
    with s.db() as db:
        for (h,) in db.execute("SELECT hash FROM api_tokens"):
            assert h not in body

    assert s.get("/api/v1/whoami", role="operator").status_code == 200
    assert tokens_of(s)["test-operator"]["last_used_at"] is not None


def test_only_engineers_manage_tokens(make_server):
    s = make_server()
    for role in ("viewer", "operator"):
        assert s.get("/api/v1/tokens", role=role).status_code == 403
        assert s.delete("/api/v1/tokens/1", role=role).status_code == 403
    assert s.get("/api/v1/tokens", role=None).status_code == 401
    assert tokens_of(s)["engineer (first start)"]["active"]


def test_revoked_token_is_refused_at_once_and_audited(make_server):
    s = make_server()
    assert s.get("/api/v1/whoami", role="operator").status_code == 200
    op = tokens_of(s)["test-operator"]
    r = s.delete(f"/api/v1/tokens/{op['id']}")
    assert r.status_code == 200, r.text
    assert r.json()["revoked_at"] is not None and not r.json()["active"]
    assert s.get("/api/v1/whoami", role="operator").status_code == 401
    again = s.delete(f"/api/v1/tokens/{op['id']}")
    assert again.status_code == 409 and "already revoked" in again.json()["detail"]
    assert tokens_of(s)["test-operator"]["active"] is False  # listed, marked revoked
    with s.db() as db:
        rows = db.execute("SELECT actor, action, target, outcome FROM audit_log "
                          "WHERE action LIKE 'DELETE%'").fetchall()
    assert [row[3] for row in rows] == [200, 409], rows
    assert all(f"/api/v1/tokens/{op['id']}" in row[2] or str(op["id"]) in row[2] for row in rows)


def test_last_engineer_token_cannot_be_revoked(make_server):
    s = make_server()
    eng = tokens_of(s)["engineer (first start)"]
    r = s.delete(f"/api/v1/tokens/{eng['id']}")
    assert r.status_code == 409 and "last active engineer" in r.json()["detail"]
    assert r.headers["Content-Type"].startswith("application/problem+json")
    assert s.get("/api/v1/whoami").status_code == 200
    # With a second engineer token the first one may go.
    out = subprocess.run([str(binary()), "token", "create", "--role", "engineer", "--name",
                          "alice", "--data-dir", str(s.data_dir)],
                         check=True, capture_output=True, text=True)
    alice = out.stdout.strip().splitlines()[-1]
    assert s.delete(f"/api/v1/tokens/{eng['id']}", token=alice).status_code == 200
    assert s.get("/api/v1/whoami").status_code == 401
    assert s.get("/api/v1/whoami", token=alice).status_code == 200


def test_bad_token_ids(make_server):
    s = make_server()
    assert s.delete("/api/v1/tokens/99999").status_code == 404
    assert s.get("/api/v1/tokens/99999").status_code == 404
    for bad in ("abc", "0", "-1", "1e3", "%ff", "99999999999999999999999"):
        r = s.delete(f"/api/v1/tokens/{bad}")
        assert r.status_code in (400, 404), (bad, r.status_code, r.text)
        assert r.headers["Content-Type"].startswith("application/problem+json")
    assert s.get("/api/v1/tokens?limit=0").status_code == 422  # out of range, as on every list
    assert s.get("/api/v1/tokens?who=1").status_code in (400, 422)  # not a parameter it takes
    page = s.get("/api/v1/tokens?limit=1&offset=0").json()
    assert page["total"] >= 1 and len(page["items"]) == 1
