"""Typed exceptions carry the problem+json fields of the server's error answers."""

import pytest

from shakelab import (Client, Conflict, Forbidden, NotFound, ProblemError, TransportError,
                      Unauthorized, ValidationError)

from conftest import SHORT_SPEC, SMALL_IDENT, Server, settle


def test_bad_token_is_unauthorized(server):
    c = Client(server.url, token="not-a-token", timeout_s=5)
    with pytest.raises(Unauthorized) as e:
        c.table()
    assert e.value.status == 401 and e.value.slug == "unauthorized" and e.value.title


def test_unknown_spec_is_not_found(client):
    with pytest.raises(NotFound) as e:
        client.get_spec(987654)
    assert e.value.status == 404 and e.value.type.endswith("/not-found")
    assert isinstance(e.value, ProblemError)


def test_invalid_spec_names_the_field(client):
    bad = dict(SHORT_SPEC, name="pytest-bad-band")
    bad["reference"] = dict(SHORT_SPEC["reference"], band_hz=[1, 6000])
    with pytest.raises(ValidationError) as e:
        client.create_spec(bad)
    err = e.value
    assert err.status == 422 and err.slug == "validation"
    assert "/reference/band_hz/1" in [x["field"] for x in err.errors]
    assert "6000" in err.detail or any("6000" in x["message"] for x in err.errors)
    assert "/reference/band_hz/1" in str(err)  # the message a user sees names it too


def test_roles_viewer_cannot_create_operator_cannot_approve(server, approved_ident):
    viewer = server.client(server.create_token("viewer"))
    assert viewer.table()["state"] in ("idle", "identifying", "running", "fault")
    with pytest.raises(Forbidden) as e:
        viewer.create_spec(dict(SHORT_SPEC, name="pytest-viewer"))
    assert e.value.status == 403
    operator = server.client(server.create_token("operator"))
    with pytest.raises(Forbidden):
        operator.approve_identification(approved_ident.id)


def test_abort_of_a_finished_run_conflicts(client, completed_run):
    with pytest.raises(Conflict) as e:
        client.abort_run(completed_run.id)
    assert e.value.status == 409 and e.value.detail


def test_delete_spec_in_use_conflicts_unused_deletes(client, completed_run):
    with pytest.raises(Conflict):
        client.delete_spec(completed_run["spec_id"])
    s = client.create_spec(dict(SHORT_SPEC, name="pytest-to-delete"))
    client.delete_spec(s.id)
    with pytest.raises(NotFound):
        client.get_spec(s.id)


def test_second_job_while_busy_conflicts(client, approved_ident, short_spec):
    settle(client)
    run = client.start_run(short_spec.id, pace="realtime")  # 2 s of wall clock: surely busy
    try:
        with pytest.raises(Conflict) as e:
            client.start_run(short_spec.id)
        assert e.value.status == 409
        with pytest.raises(Conflict):
            client.start_identification(SMALL_IDENT)
    finally:
        client.wait(run, 120)


def test_run_without_approved_identification_conflicts(tmp_path):
    fresh = Server(tmp_path)
    try:
        c = fresh.client()
        s = c.create_spec(SHORT_SPEC)
        assert c.table()["approved_identification_id"] is None
        with pytest.raises(Conflict) as e:
            c.start_run(s.id)
        assert "identification" in (e.value.detail + e.value.title).lower()
    finally:
        fresh.stop()


def test_unreachable_server_is_a_transport_error():
    import socket

    with socket.socket() as sock:  # a port nobody listens on
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    with pytest.raises(TransportError):
        Client(f"http://127.0.0.1:{port}", token="x", timeout_s=2).health()


def test_token_resolution_order(tmp_path, monkeypatch):
    from shakelab import resolve_token

    (tmp_path / "engineer.token").write_text("from-data-dir\n")
    f = tmp_path / "other"
    f.write_text("from-file\nsecond line\n")
    monkeypatch.delenv("SHAKELAB_TOKEN", raising=False)
    monkeypatch.delenv("SHAKELAB_TOKEN_FILE", raising=False)
    monkeypatch.setenv("SHAKELAB_DATA_DIR", str(tmp_path))
    assert resolve_token() == "from-data-dir"
    monkeypatch.setenv("SHAKELAB_TOKEN_FILE", str(f))
    assert resolve_token() == "from-file"
    monkeypatch.setenv("SHAKELAB_TOKEN", "from-env")
    assert resolve_token() == "from-env"
    assert resolve_token("explicit") == "explicit"
    monkeypatch.delenv("SHAKELAB_TOKEN")
    monkeypatch.delenv("SHAKELAB_TOKEN_FILE")
    monkeypatch.setenv("SHAKELAB_DATA_DIR", str(tmp_path / "missing"))
    assert resolve_token() is None
