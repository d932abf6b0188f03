"""The adversarial HTTP battery (issue 11): hostile requests against the real server while a run
is in progress. Each gets a 4xx problem+json in valid UTF-8 and never a byte of a file outside
the web root; afterwards the server is the same process, still serving, the run completed, its
resident size bounded and the audit log bounded.

The cases are built from a context (token, data directory, run id) so that they can name real
files and ids; tests/integration/test_hostile_connections.py covers connection abuse."""

import json
import os
import time

import pytest

from conftest import SMALL_IDENT, Server, random_spec
from hostile_client import check_refusal, request_bytes, send_raw

JSON = {b"Content-Type": b"application/json"}


def rss_kib(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return 0


@pytest.fixture(scope="module")
def target(tmp_path_factory):
    """A server with an approved identification and a 120 s run in progress."""
    s = Server(tmp_path_factory.mktemp("hostile"), config={"server": {"request_timeout_s": 5}})
    s.start()
    s.identify(SMALL_IDENT)
    spec = s.create_spec(random_spec(name="long", duration_s=120.0))
    run = s.run(spec["id"], wait=False)
    s.ctx = {"tok": s.token("engineer"), "data": str(s.data_dir).encode(), "run": run["id"],
             "spec": spec["id"], "pid": s.proc.pid, "rss0": rss_kib(s.proc.pid)}
    yield s
    s.stop()


def get(target_bytes, auth=False, **kw):
    return lambda c: request_bytes(b"GET", target_bytes, token=c["tok"] if auth else None, **kw)


def post(path, body, auth=True, headers=JSON):
    return lambda c: request_bytes(b"POST", path, headers=headers, body=body,
                                   token=c["tok"] if auth else None)


CASES = []


def case(name, build, statuses=range(400, 500)):
    CASES.append(pytest.param(build, statuses, id=name))


# ---- paths: traversal, every kind of slash, invalid UTF-8, control bytes, odd targets
for p in [b"//etc/passwd", b"///etc/shadow", b"/%2fetc%2fpasswd", b"//proc/self/environ",
          b"/%ff", b"/api/v1/%c3%28", b"/\xff", b"/\xc3\x28", b"/../../../etc/passwd",
          b"/..%2f..%2f..%2fetc%2fpasswd", b"/%2e%2e/%2e%2e/%2e%2e/etc/passwd",
          b"/%2e%2e%2f%2e%2e%2fetc%2fpasswd", b"/%5c..%5c..%5cetc%5cpasswd",
          b"/\\..\\..\\etc\\passwd", b"/%c0%ae%c0%ae/etc/passwd", b"/%c0%af", b"/%e0%80%af",
          b"/%ed%a0%80", b"/%f4%90%80%80", b"/%00", b"/index.html%00.js", b"/.git/config",
          b"/.env", b"/%2e/index.html", b"/./index.html", b"/api/v1//specs", b"//api/v1/specs",
          b"/api/v1/specs/", b"/api/v1/specs/1abc", b"/api/v1/specs/-1", b"/api/v1/specs/0",
          b"/api/v1/specs/99999999999999999999999", b"/api/v1/specs/1e3",
          b"/api/v1/specs/0x10", b"/api/v1/specs/%2B1", b"/api/v1/runs/1%2fsignals",
          b"/api/v1/" + b"%ff" * 2000, b"/" + b"a" * 60000, b"/%0d%0aSet-Cookie:%20x=1",
          b"/%09", b"/~root/.ssh/id_rsa", b"/%u002e%u002e/etc/passwd", b"/%%32%65",
          b"/%", b"/%zz", b"/%f0%9f%98", b"/\xf0\x9f\x98", b"/\xe2\x80\xae"]:
    case(f"path {p[:40]!r}", get(p))
    case(f"path+token {p[:40]!r}", get(p, auth=True))
for name, build in [
    ("data dir token", lambda c: request_bytes(target=b"/" + c["data"] + b"/engineer.token")),
    ("data dir db", lambda c: request_bytes(target=b"/" + c["data"] + b"/shakelab.db")),
    ("data dir %2f", lambda c: request_bytes(
        target=b"/%2f" + c["data"].lstrip(b"/").replace(b"/", b"%2f") + b"%2fshakelab.db")),
    ("data dir via ..", lambda c: request_bytes(
        target=b"/" + b"../" * 12 + c["data"].lstrip(b"/") + b"/engineer.token")),
]:
    case(name, build)
for t in [b"*", b"http://evil.example/", b"evil", b"?x", b"#frag", b"\x00", b"/a b"]:
    case(f"target {t!r}", get(t))

# ---- query strings: one strict parser for every route
for q in [b"limit=%ff", b"limit=1abc", b"limit=+5", b"limit=1e2", b"limit=0x10", b"limit=-1",
          b"limit=0", b"limit=501", b"limit=99999999999999999999", b"limit=", b"limit",
          b"limit=1&limit=2", b"offset=%zz", b"offset=-1", b"offset=1.5", b"unknown=1",
          b"spec_id=1abc", b"spec_id=%00", b"limit=%c3%28", b"limit=%0a5", b"%ff=1", b"=",
          b"limit=5%00", b"limit=\xff", b"limit=%20%35", b"limit=NaN", b"limit=1e308",
          b"&".join([b"a=1"] * 500), b"limit=" + b"9" * 5000]:
    case(f"query runs?{q[:30]!r}", get(b"/api/v1/runs?" + q, auth=True))
for q in [b"names=a,a", b"names=a,a,a,a,a,a,a,a,a,a", b",".join([b"names=a"] * 3),
          b"names=" + b",".join([b"a"] * 5000), b"names=zz", b"names=", b"names=a,,x",
          b"names=%ff", b"names=T", b"decimate=%ff", b"decimate=0", b"decimate=1e9",
          b"decimate=-3", b"decimate=2.5", b"format=xml", b"format=JSON", b"format=csv&format=csv"]:
    case(f"signals?{q[:30]!r}",
         lambda c, q=q: request_bytes(target=b"/api/v1/runs/%d/signals?" % c["run"] + q,
                                      token=c["tok"]))
for q in [b"decimate=%ff", b"decimate=0", b"decimate=x"]:
    case(f"frf?{q!r}", lambda c, q=q: request_bytes(target=b"/api/v1/identifications/1/frf?" + q,
                                                     token=c["tok"]))
# The token is for the header only on REST: in the query it authenticates nothing.
case("token in query GET", lambda c: request_bytes(target=b"/api/v1/runs?token=" + c["tok"].encode()))
case("token in query approve", lambda c: request_bytes(
    b"POST", b"/api/v1/identifications/1/approve?token=" + c["tok"].encode()))
case("token in query reset", lambda c: request_bytes(
    b"POST", b"/api/v1/table/reset?token=" + c["tok"].encode()))

# ---- headers
SPEC = json.dumps(random_spec(name="h")).encode()
for ct in [b"\xff", b"text/notjson", b"application/jsonx", b"application/json; charset=latin-1",
           b"application/xml", b"multipart/form-data; boundary=x", b"", b"application/",
           b"/json", b"application/json\x00", b"text/json", b"application/x-www-form-urlencoded",
           b"application/json, text/html", b"application/json; charset=\xff"]:
    case(f"content-type {ct!r}", post(b"/api/v1/specs", SPEC, headers={b"Content-Type": ct}))
for auth in [b"Bearer \xff\xfe", b"Bearer " + b"a" * 8000, b"Basic dXNlcjpwYXNz", b"Bearer",
             b"Bearer  ", b"Bearer a b", b"Token abc", b"Bearer \x01\x02", b"Bearer %ff"]:
    case(f"authorization {auth[:20]!r}",
         lambda c, a=auth: request_bytes(b"POST", b"/api/v1/specs", body=SPEC,
                                         headers={**JSON, b"Authorization": a}))
for name, hs in [("70 KB header", {b"X-Big": b"a" * 70000}),
                 ("9000 headers", {b"X-H%d" % i: b"v" for i in range(9000)}),
                 ("header name \\xff", {b"X\xff": b"1"}),
                 ("header name space", {b"X Y": b"1"}),
                 ("header value NUL", {b"X-N": b"a\x00b"}),
                 ("header value CR", {b"X-N": b"a\rb"})]:
    case(name, get(b"/api/v1/health", headers=hs))

# ---- bodies: encodings, absurd numbers, nesting, the values that used to pass
def spec_with(path, value):
    s = random_spec(name="b")
    node = s
    keys = path.strip("/").split("/")
    for k in keys[:-1]:
        node = node[k]
    node[keys[-1]] = value
    return json.dumps(s).encode()


for name, body in [
    ("name \\xff\\xfe", b'{"name":"\xff\xfe"}'), ("key \\xff", b'{"\xff":1}'),
    ("surrogate bytes", b'{"name":"\xed\xa0\x80"}'), ("lone \\ud800", b'{"name":"\\ud800"}'),
    ("NaN", b"NaN"), ("name NaN", b'{"name":NaN}'), ("Infinity", b'{"name":-Infinity}'),
    ("1e999999", b"1e999999"), ("deep [", b"[" * 100000), ("deep {", b'{"a":' * 10000),
    ("duplicate key", b'{"name":"a","name":"b"}'), ("empty", b""), ("BOM", b"\xef\xbb\xbf{}"),
    ("UTF-16", '{"name":"x"}'.encode("utf-16")), ("null", b"null"), ("array", b"[]"),
    ("string", b'"x"'), ("truncated", SPEC[:-5]), ("trailing", SPEC + b"}"),
    ("two documents", SPEC + SPEC), ("name 1 MB", b'{"name":"' + b"x" * 1000000 + b'"}'),
    ("name control", spec_with("/name", "a\x07b")), ("name NUL", spec_with("/name", "a\x00b")),
    ("peak 1e308", spec_with("/reference/peak_accel_m_s2", 1e308)),
    ("peak -0", spec_with("/reference/peak_accel_m_s2", -0.0)),
    ("duration 1e308", spec_with("/reference/duration_s", 1e308)),
    ("duration 1e-300", spec_with("/reference/duration_s", 1e-300)),
    ("level 1e308", spec_with("/level_db", 1e308)),
    ("band 1e-400", b'{"name":"x","reference":{"kind":"random","band_hz":[1e-400,10]}}'),
    ("big integer", spec_with("/reference/seed", 10 ** 30)),
    ("seed negative", spec_with("/reference/seed", -1)),
    ("kd 1e308", spec_with("/controller/tvc_gains/kd", 1e308)),
    ("band NaN", spec_with("/reference/band_hz", "NaN")),
    ("record 1e308", spec_with("/reference", {"kind": "record", "dt_s": 0.01,
                                              "accel_m_s2": [0, 1e308, 0, 0]})),
    ("record scale 1e308", spec_with("/reference", {"kind": "record", "dt_s": 0.01,
                                                    "accel_m_s2": [0, 1, 0, 0], "scale": 1e308})),
    ("record dt 1e-300", spec_with("/reference", {"kind": "record", "dt_s": 1e-300,
                                                  "accel_m_s2": [0, 1, 0, 0]})),
    ("record 1 sample", spec_with("/reference", {"kind": "record", "dt_s": 0.01,
                                                 "accel_m_s2": [1]})),
    ("AT2 DT=1e-300", spec_with("/reference", {
        "kind": "record", "format": "at2",
        "text": "PEER\nx\nACCELERATION TIME SERIES IN UNITS OF G\nNPTS=  4, DT= 1e-300 SEC\n"
                "0 0.1 0 0\n"})),
    ("AT2 huge NPTS", spec_with("/reference", {
        "kind": "record", "format": "at2",
        "text": "PEER\nx\nACCELERATION TIME SERIES IN UNITS OF G\nNPTS= 999999999, DT= .01 "
                "SEC\n0 0\n"})),
    ("AT2 long header", spec_with("/reference", {
        "kind": "record", "format": "at2",
        "text": "PEER\nx\nACCELERATION TIME SERIES IN UNITS OF G\n" + " " * 500000 + "\n"})),
]:
    case(f"spec body {name}", post(b"/api/v1/specs", body))
for name, body in [
    ("blocks 1e999", {"blocks": "1e999"}), ("block 1e-4", {"block_duration_s": 1e-4}),
    ("duty 1e-9", {"duty_cycle": 1e-9}), ("band 4999", {"band_hz": [4999, 4999.9]}),
    ("64 x 120 s", {"blocks": 64, "block_duration_s": 120}), ("blocks -1", {"blocks": -1}),
    ("blocks 2.5", {"blocks": 2.5}), ("blocks string", {"blocks": "16"}),
    ("amplitude 1e308", {"amplitude_v": 1e308}), ("estimator \\xff", None),
    ("simulation seed huge", {"simulation": {"seed": 10 ** 30}}),
]:
    raw = (b'{"estimator":"\xff"}' if body is None else
           json.dumps(body).replace('"1e999"', "1e999").encode())
    case(f"identification body {name}", post(b"/api/v1/identifications", raw))
for name, raw in [("spec_id 1e308", b'{"spec_id":1e308}'), ("spec_id -1", b'{"spec_id":-1}'),
                  ("spec_id string", b'{"spec_id":"1"}'), ("spec_id 1.5", b'{"spec_id":1.5}'),
                  ("spec_id 2^63", b'{"spec_id":9223372036854775808}'),
                  ("identification NaN", b'{"spec_id":1,"identification_id":NaN}'),
                  ("unknown key", b'{"spec_id":1,"x":1}'), ("spec_id missing", b"{}")]:
    case(f"run body {name}", post(b"/api/v1/runs", raw))
case("run while running 409", lambda c: request_bytes(
    b"POST", b"/api/v1/runs", headers=JSON, token=c["tok"],
    body=json.dumps({"spec_id": c["spec"]}).encode()), statuses={409})
case("body to GET route", lambda c: request_bytes(b"GET", b"/api/v1/health", body=b"x" * 10,
                                                  headers=JSON), statuses=range(200, 500))

# ---- methods and framing
for m in [b"TRACE", b"CONNECT", b"FOO", b"GET\xff", b"get", b"PATCH", b"PUT", b"G ET"]:
    case(f"method {m!r}", lambda c, m=m: request_bytes(m, b"/api/v1/specs", token=c["tok"]))
case("DELETE health", lambda c: request_bytes(b"DELETE", b"/api/v1/health"))
# An obsolete line folding may be read as a space (RFC 9112 5.2): a 200 is the documented success.
case("framing folded header",
     lambda c: b"GET /api/v1/health HTTP/1.1\r\nHost: x\r\nX-A: 1\r\n continued\r\n\r\n",
     statuses=range(200, 500))
for name, raw in [
    ("CL negative", b"POST /api/v1/specs HTTP/1.1\r\nHost: x\r\nContent-Length: -1\r\n\r\n"),
    ("CL huge", b"POST /api/v1/specs HTTP/1.1\r\nHost: x\r\nContent-Length: 99999999999999999999\r\n\r\n"),
    ("CL 100 MB", b"POST /api/v1/specs HTTP/1.1\r\nHost: x\r\nContent-Length: 104857600\r\n\r\n"),
    ("CL twice", b"POST /api/v1/specs HTTP/1.1\r\nHost: x\r\nContent-Length: 2\r\nContent-Length: 3\r\n\r\n{}"),
    ("CL and TE", b"POST /api/v1/specs HTTP/1.1\r\nHost: x\r\nContent-Length: 3\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n"),
    ("bad chunk", b"POST /api/v1/specs HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n"),
    ("chunk size huge", b"POST /api/v1/specs HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\nffffffffffffffffff\r\n"),
    ("TE gzip", b"POST /api/v1/specs HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: gzip\r\n\r\n"),
    ("HTTP/9.9", b"GET /api/v1/health HTTP/9.9\r\nHost: x\r\n\r\n"),
    ("HTTP/1.1 junk", b"GET /api/v1/health HTTP/1.1 junk\r\nHost: x\r\n\r\n"),
    ("no version", b"GET /api/v1/health\r\n\r\n"),
    ("LF only junk", b"\n\n\nxyz\n\n"),
    ("binary garbage", bytes(range(256)) * 4),
    ("TLS hello", b"\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03" + b"\x00" * 200),
]:
    case(f"framing {name}", lambda c, raw=raw: raw)

# ---- the telemetry WebSocket handshake
WS = {b"Upgrade": b"websocket", b"Connection": b"Upgrade", b"Sec-WebSocket-Version": b"13",
      b"Sec-WebSocket-Key": b"dGhlIHNhbXBsZSBub25jZQ=="}
for name, query, extra in [
    ("origin \\xff", b"?token={tok}", {b"Origin": b"http://\xff"}),
    ("origin evil", b"?token={tok}", {b"Origin": b"http://evil.example"}),
    ("origin = host", b"?token={tok}", {b"Origin": b"http://evil.example", b"Host": b"evil.example"}),
    ("origin null", b"?token={tok}", {b"Origin": b"null"}),
    ("no token", b"", {}), ("token %ff", b"?token=%ff", {}), ("token twice", b"?token={tok}&token={tok}", {}),
    ("rate NaN", b"?token={tok}&rate_hz=NaN", {}), ("rate 1e308", b"?token={tok}&rate_hz=1e308", {}),
    ("rate -1", b"?token={tok}&rate_hz=-1", {}), ("unknown param", b"?token={tok}&x=1", {}),
    ("version 99", b"?token={tok}", {b"Sec-WebSocket-Version": b"99"}),
    ("no key", b"?token={tok}", {b"Sec-WebSocket-Key": b""}),
]:
    case(f"websocket {name}", lambda c, q=query, e=extra: request_bytes(
        b"GET", b"/api/v1/telemetry" + q.replace(b"{tok}", c["tok"].encode()),
        headers={**WS, **e}))


@pytest.mark.parametrize("build,statuses", CASES)
def test_hostile_request(target, build, statuses):
    raw = build(target.ctx)
    a = send_raw(target.port, raw)
    if a is None and statuses == range(400, 500):
        # Closing without an answer is allowed only for bytes that are not HTTP at all.
        assert not raw.split(b"\r\n")[0].endswith(b"HTTP/1.1"), raw[:80]
    else:
        assert a is not None, "the server closed the connection without an answer"
        if a.status >= 400 or min(statuses) >= 400:
            check_refusal(a, statuses)
        assert target.ctx["tok"].encode() not in a.body
    assert target.proc.poll() is None, "the server died"


def test_battery_size():
    assert len(CASES) >= 150, len(CASES)


def test_after_the_battery(target):
    c = target.ctx
    assert target.proc.pid == c["pid"] and target.proc.poll() is None
    assert target.get("/api/v1/health").status_code == 200
    run = target.wait_status(f"/api/v1/runs/{c['run']}", {"completed", "aborted", "failed",
                                                          "interrupted"}, timeout_s=240)
    assert run["status"] == "completed", run
    # Resident size bounded across the battery (the 1 MB bodies and 100 k-deep nesting included).
    growth_mib = (rss_kib(target.proc.pid) - c["rss0"]) / 1024
    print(f"server RSS growth across {len(CASES)} hostile requests: {growth_mib:.1f} MiB")
    assert growth_mib < 300, growth_mib
    # The audit log keeps anonymous refusals bounded: rows cut to 256 bytes, rate-limited.
    with target.db() as db:
        rows = db.execute("SELECT target FROM audit_log WHERE actor = 'anonymous'").fetchall()
    assert all(len(t.encode()) <= 256 for (t,) in rows)
    assert len(rows) <= 20 + 2 * 300, len(rows)
