"""The OpenAPI document parses, is 3.1, is the checked-in api/openapi.json, and documents exactly
the routes the server serves."""

import json
import re

import jsonschema

import pytest
import requests

from conftest import REPO

METHODS = {"get", "post", "put", "patch", "delete"}


@pytest.fixture(scope="module")
def doc(lab):
    r = requests.get(lab.url("/api/v1/openapi.json"), timeout=10)
    assert r.status_code == 200
    assert r.headers["Content-Type"].startswith("application/json")
    return r.json()


def documented(doc):
    return {(m.upper(), p) for p, item in doc["paths"].items() for m in item if m in METHODS}


def concrete(path):
    return path.replace("{id}", "1")


def test_document_is_openapi_3(doc):
    assert re.fullmatch(r"3\.\d+\.\d+", doc["openapi"])
    assert doc["info"]["title"] and doc["info"]["version"]
    assert doc["paths"]
    # Every $ref points at a component that exists.
    text = str(doc)
    for name in set(re.findall(r"#/components/schemas/([A-Za-z0-9_]+)", text)):
        assert name in doc["components"]["schemas"], name


def test_served_document_is_the_checked_in_one_with_the_project_version(doc):
    # api/openapi.json is the contract's one source; the server embeds it at build. The route
    # table is checked against it in C++ (tests/server/test_route_table.cpp), every response of
    # this suite against its schemas (contract.py).
    source = json.loads((REPO / "api" / "openapi.json").read_text())
    version = re.search(r"project\(shakelab VERSION ([0-9.]+)",
                        (REPO / "CMakeLists.txt").read_text()).group(1)
    assert doc["openapi"] == "3.1.0"
    assert doc["info"]["version"] == version
    source["info"]["version"] = version
    assert doc == source


def test_every_schema_is_valid_json_schema_2020_12(doc):
    for name, schema in doc["components"]["schemas"].items():
        jsonschema.Draft202012Validator.check_schema(schema)


def test_every_documented_operation_is_served(lab, doc):
    for method, path in sorted(documented(doc)):
        if path == "/api/v1/telemetry":
            continue  # a WebSocket; see test_telemetry
        kw = {}
        if method in ("POST",):
            kw = {"data": "{}", "headers": {"Content-Type": "application/json"}}
        if method == "DELETE":
            path = "/api/v1/specs/999999"
        r = lab.request(method, concrete(path).replace("/1", "/999999"), role="viewer", **kw)
        # Served: whatever the answer, it is not the router's 404-no-route nor a 405.
        assert r.status_code != 405, (method, path, r.text)
        if r.status_code == 404:
            assert "no resource at" not in r.json()["detail"], (method, path)


def test_undocumented_routes_are_not_served(lab, doc):
    probes = [("GET", "/api/v1/users"), ("GET", "/api/v2/table"), ("POST", "/api/v1/table"),
              ("PUT", "/api/v1/specs/1"), ("PATCH", "/api/v1/runs/1"),
              ("DELETE", "/api/v1/runs/1/signals"), ("GET", "/api/v1/runs/1/frf"),
              ("DELETE", "/api/v1/identifications/1")]
    docs = documented(doc)
    for method, path in probes:
        assert (method, path.replace("/1", "/{id}")) not in docs
        r = lab.request(method, path, role="engineer")
        assert r.status_code in (404, 405), (method, path, r.status_code)
        if r.status_code == 405:
            allowed = {m.strip() for m in r.headers["Allow"].split(",")}
            templ = re.sub(r"/\d+(?=/|$)", "/{id}", path)
            assert allowed == {m for m, p in docs if p == templ}, (path, allowed)


def test_metrics_prometheus_text(lab):
    # A viewer token is needed (CONTRACT.md, OpenAPI).
    assert requests.get(lab.url("/metrics"), timeout=10).status_code == 401
    lab.get("/api/v1/table")
    r = lab.get("/metrics", role="viewer")
    assert r.status_code == 200
    assert r.headers["Content-Type"].startswith("text/plain")
    text = r.text
    m = re.search(r'^shakelab_http_requests_total\{method="GET",route="/api/v1/table",'
                  r'status="200"\} (\d+)$', text, re.M)
    assert m and int(m.group(1)) >= 1, text[:2000]
    # The shared server ran an identification: the loop counted cycles.
    cycles = re.search(r"^shakelab_loop_cycles_total (\d+)$", text, re.M)
    assert cycles and int(cycles.group(1)) > 0
    assert re.search(r'^shakelab_loop_compute_seconds\{quantile="0.99"\} \S+$', text, re.M)
    assert re.search(r'^shakelab_table_state\{state="idle"\} 1$', text, re.M)
    # Every sample line is `name{labels} value`, value a number.
    for line in text.splitlines():
        if line and not line.startswith("#"):
            assert re.fullmatch(r'[a-zA-Z_:][a-zA-Z0-9_:]*(\{.*\})? [-+0-9.eEinfNa]+', line), line
