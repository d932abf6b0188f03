"""Every response the integration suite receives is checked against the OpenAPI document
(api/openapi.json, the contract's one source): its status must be documented for the operation,
its Content-Type must be one the document lists for that status, and a JSON body must validate
against the schema there (JSON Schema 2020-12, Debian's python3-jsonschema). A response to a
path no operation matches (the router's 404/405, the web monitor's files) must, when it is
problem+json, validate against the Problem schema.

install() wraps requests.Session.send, so every test's requests -- through Server.request or
requests.get directly -- is checked without each test asking for it. A violation raises
ContractViolation (an AssertionError) from the request call, naming the operation and the field.
"""

import json
import os
import re
from pathlib import Path
from urllib.parse import urlsplit

import jsonschema
import requests

REPO = Path(__file__).resolve().parents[2]
DOC = json.loads((REPO / "api" / "openapi.json").read_text())
METHODS = {"get", "put", "post", "delete", "patch"}


# Set to a file name to log violations instead of failing (to survey a change to the document).
_LOG = os.environ.get("SHAKELAB_CONTRACT_LOG")


class ContractViolation(AssertionError):
    pass


def _template_regex(path):
    return re.compile("^" + re.sub(r"\\\{[^}]+\\\}", "[^/]+", re.escape(path)) + "$")


# Literal paths before templated ones, so /api/v1/runs never matches a {id} route by accident.
_ROUTES = sorted(((p, _template_regex(p)) for p in DOC["paths"]), key=lambda x: "{" in x[0])


def _validator(schema):
    # The response schema inside a root that holds the components, so "#/components/..." refs
    # resolve against the document.
    root = {"$schema": "https://json-schema.org/draft/2020-12/schema",
            "components": DOC["components"], "allOf": [schema]}
    return jsonschema.Draft202012Validator(root)


_PROBLEM = _validator({"$ref": "#/components/schemas/Problem"})
_TELEMETRY = _validator({"$ref": "#/components/schemas/TelemetryMessage"})
_cache = {}


def check_telemetry_message(msg):
    """Raises ContractViolation unless `msg` (text or parsed JSON) is a TelemetryMessage of the
    document: a server -> client message of the telemetry WebSocket (hello, state, event,
    frame, or the rate/error answer to a client's message). Returns the parsed message."""
    if isinstance(msg, (str, bytes)):
        try:
            msg = json.loads(msg)
        except ValueError as e:
            raise ContractViolation(f"telemetry message: not JSON ({e})") from None
    kind = msg.get("type") if isinstance(msg, dict) else None
    # The branch the message's own type names, so that a violation says what is wrong in it
    # rather than that none of the branches matched.
    name = {"hello": "TelemetryHello", "state": "TelemetryState", "event": "TelemetryEvent",
            "frame": "TelemetryFrame", "rate": "TelemetryRate", "error": "TelemetryError"}.get(kind)
    validator = _TELEMETRY if name is None else _cache.setdefault(
        ("ws", name), _validator({"$ref": f"#/components/schemas/{name}"}))
    errors = sorted(validator.iter_errors(msg), key=lambda e: list(e.absolute_path))
    if errors:
        said = ["at /" + "/".join(str(p) for p in e.absolute_path) + ": " + e.message[:200]
                for e in errors[:5]]
        raise ContractViolation(f"telemetry {kind!r} message: {len(errors)} violation(s), "
                                + "; ".join(said))
    return msg


def operation(method, path):
    """(path template, operation object) or (None, None)."""
    for templ, rx in _ROUTES:
        if rx.match(path):
            return templ, DOC["paths"][templ].get(method.lower())
    return None, None


def _check_body(validator, resp, where):
    try:
        body = resp.json()
    except ValueError as e:
        raise ContractViolation(f"{where}: the body is not JSON ({e})") from None
    errors = sorted(validator.iter_errors(body), key=lambda e: list(e.absolute_path))
    if errors:
        said = []
        for e in errors[:5]:
            # Inside an anyOf/oneOf (a nullable object) say what failed in the branch that came
            # closest, not that no branch matched.
            while e.context:
                e = min(e.context, key=lambda c: (-len(c.absolute_path), c.validator in ("type", "anyOf")))
            ptr = "/" + "/".join(str(p) for p in e.absolute_path)
            said.append(f"at {ptr}: {e.message[:200]}")
        raise ContractViolation(f"{where}: {len(errors)} violation(s), " + "; ".join(said))


def check(method, path, resp):
    """Raises ContractViolation when `resp` is not what the document says `method path` answers."""
    if resp.status_code == 101:
        return  # the telemetry WebSocket's upgrade; its messages: check_telemetry_message()
    ctype = resp.headers.get("Content-Type", "").split(";")[0].strip().lower()
    templ, op = operation(method, path)
    where = f"{method} {path} -> {resp.status_code}"
    if op is None:
        if ctype == "application/problem+json":
            _check_body(_PROBLEM, resp, where)
        return
    where = f"{method} {templ} -> {resp.status_code}"
    responses = op["responses"]
    documented = responses.get(str(resp.status_code)) or responses.get("default")
    if documented is None:
        raise ContractViolation(f"{where}: status not documented (documented: "
                                f"{', '.join(sorted(responses))})")
    content = documented.get("content", {})
    if not content:
        if resp.content and method != "HEAD":
            raise ContractViolation(f"{where}: a body where the document gives none")
        return
    if ctype not in content:
        raise ContractViolation(f"{where}: Content-Type {ctype!r} not documented "
                                f"({', '.join(content)})")
    schema = content[ctype].get("schema")
    if schema is None or not (ctype == "application/json" or ctype.endswith("+json")):
        return
    key = (templ, method, str(resp.status_code), ctype)
    if key not in _cache:
        _cache[key] = _validator(schema)
    _check_body(_cache[key], resp, where)


def install():
    """Checks every response of requests.Session.send to a loopback server."""
    original = requests.Session.send
    if getattr(original, "_shakelab_contract", False):
        return

    def send(self, request, **kw):
        resp = original(self, request, **kw)
        url = urlsplit(request.url)
        if url.hostname in ("127.0.0.1", "localhost") and not kw.get("stream"):
            try:
                check(request.method, url.path, resp)
            except ContractViolation as e:
                if not _LOG:
                    raise
                with open(_LOG, "a") as f:
                    f.write(f"{e}\n")
        return resp

    send._shakelab_contract = True
    requests.Session.send = send
