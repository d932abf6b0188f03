"""Error paths: status and RFC 7807 problem+json body (type slug, field pointer); a refused
command changes nothing."""

import json
import math

import requests

from conftest import DATA, SMALL_IDENT, assert_problem, random_spec


def counts(s):
    return (s.get("/api/v1/specs").json()["total"], s.get("/api/v1/runs").json()["total"],
            s.get("/api/v1/identifications").json()["total"])


def table_state(s):
    t = s.get("/api/v1/table").json()
    return t["state"], t["approved_identification_id"], t["current_job"]


def test_malformed_json_400(lab):
    r = lab.request("POST", "/api/v1/specs", role="operator", data='{"name": "x", ',
                    headers={"Content-Type": "application/json"})
    assert_problem(r, 400, "malformed-json")


def test_wrong_content_type_415(lab):
    r = lab.request("POST", "/api/v1/specs", role="operator", data="name=x",
                    headers={"Content-Type": "application/x-www-form-urlencoded"})
    assert_problem(r, 415, "unsupported-media-type")


def test_body_too_large_413(make_server):
    s = make_server(config={"server": {"body_limit_bytes": 4096}})
    before = counts(s)

    def record_spec(n):
        spec = random_spec(name="record")
        spec["reference"] = {"kind": "record", "dt_s": 0.005,
                             "accel_m_s2": [round(0.5 * math.sin(0.3 * k), 6) for k in range(n)]}
        return spec

    big = record_spec(600)
    assert len(json.dumps(big)) > 4096
    assert_problem(s.post("/api/v1/specs", big, role="operator"), 413, "payload-too-large")
    assert counts(s) == before
    # Below the limit the same kind of body is accepted: the size, not the content, was refused.
    small = record_spec(200)
    assert len(json.dumps(small)) < 4096
    r = s.post("/api/v1/specs", small, role="operator")
    assert r.status_code == 201, r.text
    assert counts(s)[0] == before[0] + 1


def test_unknown_route_and_id_404(lab):
    assert_problem(lab.get("/api/v1/nothing-here"), 404, "not-found")
    assert_problem(lab.get("/api/v1/specs/999999"), 404, "not-found")
    assert_problem(lab.get("/api/v1/runs/999999"), 404, "not-found")
    assert_problem(lab.get("/api/v1/identifications/999999"), 404, "not-found")
    assert_problem(lab.get("/api/v1/specs/abc"), 404, "not-found")
    r = lab.post("/api/v1/runs", {"spec_id": 999999}, role="operator")
    assert_problem(r, 404, "not-found")


def test_wrong_method_405_with_allow(lab):
    r = lab.request("PUT", "/api/v1/specs")
    p = assert_problem(r, 405, "method-not-allowed")
    allow = {m.strip() for m in r.headers["Allow"].split(",")}
    assert allow == {"GET", "POST"}
    assert p["allow"] == r.headers["Allow"]
    r = lab.request("DELETE", "/api/v1/table")
    assert_problem(r, 405, "method-not-allowed")
    assert "GET" in r.headers["Allow"]


def test_run_without_approved_identification_409(make_server):
    s = make_server()
    spec = s.create_spec(random_spec())
    before = counts(s), table_state(s)
    r = s.post("/api/v1/runs", {"spec_id": spec["id"]}, role="operator")
    assert_problem(r, 409, "conflict")
    assert (counts(s), table_state(s)) == before


def test_approve_non_completed_identification_409(make_server):
    s = make_server()
    # A larger identification stays queued/running long enough to be refused approval.
    r = s.post("/api/v1/identifications", dict(SMALL_IDENT, blocks=16, block_duration_s=20),
               role="operator")
    assert r.status_code == 202
    ident_id = r.json()["id"]
    a = s.post(f"/api/v1/identifications/{ident_id}/approve", role="engineer")
    assert_problem(a, 409, "conflict")
    assert s.get(f"/api/v1/identifications/{ident_id}").json()["approved"] is False
    assert s.get("/api/v1/table").json()["approved_identification_id"] is None
    # FRF of an unfinished identification is a conflict too.
    assert_problem(s.get(f"/api/v1/identifications/{ident_id}/frf"), 409, "conflict")


def test_second_run_while_running_409(make_server):
    s = make_server()
    s.identify()
    spec = s.create_spec(random_spec(name="long", duration_s=30.0))
    first = s.run(spec["id"], wait=False, pace="realtime")
    s.wait_status(f"/api/v1/runs/{first['id']}", {"running"})
    before = counts(s)
    r = s.post("/api/v1/runs", {"spec_id": spec["id"]}, role="operator")
    assert_problem(r, 409, "conflict")
    r = s.post("/api/v1/identifications", SMALL_IDENT, role="operator")
    assert_problem(r, 409, "conflict")
    assert counts(s) == before
    t = s.get("/api/v1/table").json()
    assert t["state"] == "running" and t["current_job"]["id"] == first["id"]
    assert s.post(f"/api/v1/runs/{first['id']}/abort", role="operator").status_code == 202
    s.wait_status(f"/api/v1/runs/{first['id']}", {"aborted"})


def test_delete_spec_used_by_a_run_409(lab):
    spec = lab.create_spec(random_spec(name="to-keep", duration_s=1.0))
    lab.run(spec["id"])
    before = counts(lab)
    r = lab.delete(f"/api/v1/specs/{spec['id']}", role="operator")
    assert_problem(r, 409, "conflict")
    assert counts(lab) == before
    assert lab.get(f"/api/v1/specs/{spec['id']}").status_code == 200
    # An unused spec can be deleted.
    unused = lab.create_spec(random_spec(name="to-delete"))
    assert lab.delete(f"/api/v1/specs/{unused['id']}", role="operator").status_code == 204
    assert lab.get(f"/api/v1/specs/{unused['id']}").status_code == 404


def _invalid_spec(lab, spec, field, status=422, slug="validation"):
    before = counts(lab)
    # json.dumps (not requests' json=, which refuses NaN) so a NaN goes out as a bare token.
    r = lab.request("POST", "/api/v1/specs", role="operator", data=json.dumps(spec),
                    headers={"Content-Type": "application/json"})
    p = assert_problem(r, status, slug, field=field)
    assert counts(lab) == before
    return p


def test_band_above_nyquist_422(lab):
    p = _invalid_spec(lab, random_spec(band=(1.0, 6000.0)), "/reference/band_hz/1")
    assert "6000" in p["detail"]


def test_nan_in_record_400_naming_the_field(lab):
    spec = random_spec()
    samples = [0.0, 0.1, 0.2, 0.1] * 4
    samples[2] = math.nan
    spec["reference"] = {"kind": "record", "dt_s": 0.005, "accel_m_s2": samples}
    # json.dumps writes a bare NaN token: not JSON (RFC 8259), so 400, naming the field.
    _invalid_spec(lab, spec, "/reference/accel_m_s2/2", status=400, slug="malformed-json")


def test_record_beyond_stroke_422(lab):
    spec = random_spec()
    text = (DATA / "northridge-1994-rinaldi-228.at2").read_text()
    spec["reference"] = {"kind": "record", "format": "at2", "text": text, "scale": 1.0}
    p = _invalid_spec(lab, spec, "/reference")
    assert "scale" in p["detail"]
    # A scaled-down record fits (the refusal was the displacement, not the file).
    spec["reference"]["scale"] = 0.05
    assert lab.post("/api/v1/specs", spec, role="operator").status_code == 201


def test_level_out_of_range_422(lab):
    _invalid_spec(lab, random_spec(level_db=20.0), "/level_db")
    _invalid_spec(lab, random_spec(level_db=-41.0), "/level_db")


def test_unknown_key_422(lab):
    spec = random_spec()
    spec["reference"]["colour"] = "blue"
    _invalid_spec(lab, spec, "/reference/colour")


def test_401_without_and_with_bad_token(lab):
    r = requests.get(lab.url("/api/v1/table"), timeout=10)
    assert_problem(r, 401, "unauthorized")
    assert r.headers.get("WWW-Authenticate", "").startswith("Bearer")
    r = lab.get("/api/v1/table", token="not-a-token")
    assert_problem(r, 401, "unauthorized")
    before = counts(lab)
    r = lab.post("/api/v1/specs", random_spec(), token="not-a-token")
    assert_problem(r, 401, "unauthorized")
    assert counts(lab) == before
    # No auth needed for health and the OpenAPI document.
    assert requests.get(lab.url("/api/v1/health"), timeout=10).status_code == 200
    assert requests.get(lab.url("/api/v1/openapi.json"), timeout=10).status_code == 200


def test_403_viewer_cannot_create_operator_cannot_approve(lab):
    before = counts(lab), table_state(lab)
    assert_problem(lab.post("/api/v1/specs", random_spec(), role="viewer"), 403, "forbidden")
    assert_problem(lab.post("/api/v1/identifications", SMALL_IDENT, role="viewer"), 403,
                   "forbidden")
    ident_id = lab.get("/api/v1/table").json()["approved_identification_id"]
    spec_id = lab.get("/api/v1/specs").json()["items"][0]["id"]
    assert_problem(lab.post("/api/v1/runs", {"spec_id": spec_id}, role="viewer"), 403,
                   "forbidden")
    r = lab.post(f"/api/v1/identifications/{ident_id}/approve", role="operator")
    assert_problem(r, 403, "forbidden")
    assert (counts(lab), table_state(lab)) == before
    # The viewer can read.
    assert lab.get("/api/v1/table", role="viewer").status_code == 200
    assert lab.get("/api/v1/whoami", role="viewer").json()["role"] == "viewer"


def test_table_reset_when_not_in_fault_409(lab):
    assert_problem(lab.post("/api/v1/table/reset", role="operator"), 409, "conflict")
    assert lab.get("/api/v1/table").json()["state"] == "idle"
