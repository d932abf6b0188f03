"""A tiny in-memory stand-in for the ShakeLab server, for developing the clients while the real
server is not built (SHAKELAB_FAKE_SERVER=1 in the pytest suite, or run this file directly:
``python3 tests/fake_server.py --port 8099 --data-dir /tmp/fake``). It follows api/CONTRACT.md
loosely: the physics is fake (a = aref + noise), the resource shapes and error answers are not.
It is never used when the real binary is available unless asked for.
"""

from __future__ import annotations

import argparse
import base64
import datetime as dt
import hashlib
import json
import queue
import secrets
import socket
import struct
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from urllib.parse import parse_qs, urlsplit

import numpy as np

DT = 1e-4
PROBLEM = "https://shakelab.dev/problems/"


def now():
    return dt.datetime.now(dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")


class Problem(Exception):
    def __init__(self, status, slug, title, detail="", errors=None):
        super().__init__(detail)
        self.status, self.slug, self.title, self.detail, self.errors = status, slug, title, detail, errors or []


class Lab:
    def __init__(self, data_dir: Path, static_dir: Path | None):
        self.lock = threading.RLock()
        self.specs, self.idents, self.runs, self.signals = {}, {}, {}, {}
        self.ids = {"spec": 0, "ident": 0, "run": 0}
        self.state, self.current, self.approved = "idle", None, None
        self.clients: list[queue.Queue] = []
        self.static_dir = static_dir
        data_dir.mkdir(parents=True, exist_ok=True)
        self.tokens = {}
        tok = secrets.token_hex(16)
        (data_dir / "engineer.token").write_text(tok + "\n")
        self.tokens[tok] = ("engineer", "engineer")
        self.tokens["viewer-token"] = ("viewer", "viewer")
        self.tokens["operator-token"] = ("operator", "operator")

    def next_id(self, k):
        self.ids[k] += 1
        return self.ids[k]

    def broadcast(self, msg):
        text = json.dumps(msg)
        for q in list(self.clients):
            try:
                q.put_nowait(text)
            except queue.Full:
                pass

    def busy(self):
        if self.state == "fault":
            raise Problem(409, "conflict", "Table in fault", "the table is in fault; reset it first")
        if self.current is not None:
            raise Problem(409, "conflict", "Table busy",
                          f"{self.current['type']} {self.current['id']} is in progress")

    # ---- jobs
    def start_job(self, kind, rec, duration_s):
        self.current = {"type": kind, "id": rec["id"], "progress": 0.0, "elapsed_s": 0.0}
        self.state = "identifying" if kind == "identification" else "running"
        threading.Thread(target=self._job, args=(kind, rec, duration_s), daemon=True).start()

    def _job(self, kind, rec, duration_s):
        job = {"type": kind, "id": rec["id"]}
        time.sleep(0.05)
        with self.lock:
            rec["status"], rec["started_at"] = "running", now()
            self.broadcast({"type": "state", "state": self.state, "job": job})
            self.broadcast({"type": "event", "event": "job_started", "job": job, "t_s": 0.0})
        wall = duration_s if (rec.get("request") or {}).get("pace") == "realtime" else min(2.0, duration_s)
        frames = max(1, int(wall * 25))
        n = len(self.signals[rec["id"]]["aref"]) if kind == "run" else 0
        seq = 0
        for k in range(frames):
            if rec.get("_abort"):
                break
            time.sleep(wall / frames)
            frac = (k + 1) / frames
            with self.lock:
                self.current["progress"] = frac
                rec["progress"] = frac
                self.current["elapsed_s"] = frac * duration_s
            if kind == "run":
                s = self.signals[rec["id"]]
                i0, i1 = int(k / frames * n), int(frac * n)
                samples = {nm: s[nm][i0:i1:10].tolist() for nm in ("aref", "a", "err", "x", "dp", "ysp", "u")}
                e = s["err"][:i1]
            else:
                samples = {nm: [0.0] * 40 for nm in ("aref", "a", "err", "x", "dp", "ysp", "u")}
                e = np.zeros(1)
            seq += 1
            self.broadcast({"type": "frame", "seq": seq, "t0_s": k / frames * duration_s, "dt_s": 1e-3,
                            "job": job, "dropped": 0, "samples": samples, "state": self.state,
                            "rms_error_m_s2": float(np.sqrt(np.mean(e ** 2))) if len(e) else 0.0})
        with self.lock:
            if kind == "run":
                s = self.signals[rec["id"]]
                err = s["err"]
                spec = self.specs[rec["spec_id"]]
                thr = spec["spec"]["acceptance"]["accel_error_rms_m_s2"]
                rms = float(np.sqrt(np.mean(err ** 2)))
                rec["metrics"] = {"accel_error_rms_m_s2": rms, "accel_error_peak_m_s2": float(np.max(np.abs(err))),
                                  "accel_error_rms_rel": rms / float(np.sqrt(np.mean(s["aref"] ** 2))),
                                  "peak_displacement_m": float(np.max(np.abs(s["x"]))),
                                  "peak_velocity_m_s": 0.1, "peak_accel_m_s2": float(np.max(np.abs(s["a"]))),
                                  "reference_peak_accel_m_s2": float(np.max(np.abs(s["aref"]))),
                                  "duration_s": duration_s,
                                  "band_rms_error_m_s2": [{"band_hz": [1, 10], "rms_m_s2": rms / 3},
                                                          {"band_hz": [10, 40], "rms_m_s2": rms / 2},
                                                          {"band_hz": [40, 80], "rms_m_s2": rms / 1.5}],
                                  "acceptance_passed": rms <= thr}
                if rec.get("_abort"):
                    rec["status"], rec["abort_reason"], rec["abort_detail"] = "aborted", "operator", "aborted by API"
                else:
                    rec["status"] = "completed"
            else:
                rec["status"] = "completed"
                rec["hydraulic_parameters"] = {"area_m2": 5.9e-3, "bulk_modulus_pa": 1.5e9}
                rec["quality"] = {"min_coherence_in_band": 0.97, "mean_coherence_in_band": 0.99,
                                  "low_coherence_bins": 0, "band_hz": rec["request"]["band_hz"],
                                  "condition_number": 12.0, "fit_residual_rel": 1e-3}
            rec["finished_at"], rec["progress"] = now(), 1.0
            self.current, self.state = None, "idle"
            self.broadcast({"type": "event", "event": "job_finished", "job": job, "t_s": duration_s,
                            "reason": rec.get("abort_reason")})
            self.broadcast({"type": "state", "state": "idle", "job": None})


def make_signals(spec, level_db, noise):
    ref = spec["reference"]
    dur = float(ref.get("duration_s", 2.0))
    n = int(dur / DT)
    t = np.arange(n) * DT
    rng = np.random.default_rng(ref.get("seed", 1))
    f = np.fft.rfftfreq(n, DT)
    lo, hi = ref.get("band_hz", [1, 80])
    x = np.fft.irfft(np.fft.rfft(rng.standard_normal(n)) * ((f >= lo) & (f <= hi)), n)
    aref = x / np.max(np.abs(x)) * ref.get("peak_accel_m_s2", 5.0) * 10 ** (level_db / 20)
    a = aref + (0.3 if noise else 0.1) * rng.standard_normal(n) * np.sin(np.pi * t / dur)
    return {"t": t, "aref": aref, "a": a, "err": aref - a, "x": 0.001 * np.sin(2 * np.pi * t),
            "dp": 1e3 * aref, "ysp": 1e-5 * aref, "u": 0.1 * aref}


class Handler(BaseHTTPRequestHandler):
    lab: Lab
    protocol_version = "HTTP/1.1"

    def log_message(self, *a):
        pass

    def _send(self, status, body=None, ctype="application/json", headers=None):
        data = b"" if body is None else (body if isinstance(body, bytes) else json.dumps(body).encode())
        self.send_response(status)
        if body is not None:
            self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(data)))
        for k, v in (headers or {}).items():
            self.send_header(k, v)
        self.end_headers()
        self.wfile.write(data)

    def _auth(self, need):
        q = parse_qs(urlsplit(self.path).query)
        h = self.headers.get("Authorization", "")
        tok = h[7:] if h.startswith("Bearer ") else (q.get("token", [""])[0])
        if tok not in self.lab.tokens:
            raise Problem(401, "unauthorized", "Unauthorized", "missing or invalid bearer token")
        name, role = self.lab.tokens[tok]
        order = ["viewer", "operator", "engineer"]
        if order.index(role) < order.index(need):
            raise Problem(403, "forbidden", "Forbidden", f"role {role} may not do this; {need} needed")
        return name, role

    def _body(self):
        raw = self._raw
        if raw and "json" not in (self.headers.get("Content-Type") or ""):
            raise Problem(415, "unsupported-media-type", "Unsupported media type", "send application/json")
        try:
            return json.loads(raw) if raw else {}
        except ValueError as e:
            raise Problem(400, "malformed-json", "Malformed JSON", str(e))

    def do_GET(self):
        self._dispatch("GET")

    def do_POST(self):
        self._dispatch("POST")

    def do_DELETE(self):
        self._dispatch("DELETE")

    def _dispatch(self, method):
        url = urlsplit(self.path)
        n = int(self.headers.get("Content-Length") or 0)
        self._raw = self.rfile.read(n) if n else b""
        try:
            self._route(method, url.path, {k: v[-1] for k, v in parse_qs(url.query).items()})
        except Problem as p:
            self._send(p.status, {"type": PROBLEM + p.slug, "title": p.title, "status": p.status,
                                  "detail": p.detail, "instance": url.path, "errors": p.errors},
                       "application/problem+json")

    def _route(self, m, path, q):
        lab = self.lab
        parts = [p for p in path.split("/") if p]
        if parts[:2] != ["api", "v1"]:
            return self._static(path)
        r = parts[2:]
        if r == ["health"]:
            return self._send(200, {"status": "ok", "version": "0.1.0-fake", "plant": "simulated"})
        if r == ["telemetry"]:
            self._auth("viewer")
            return self._websocket(q)
        name, role = self._auth("viewer")
        with lab.lock:
            if r == ["whoami"]:
                return self._send(200, {"name": name, "role": role})
            if r == ["table"] and m == "GET":
                return self._send(200, self._table())
            if r == ["table", "reset"] and m == "POST":
                self._auth("operator")
                if lab.state != "fault":
                    raise Problem(409, "conflict", "Not in fault", "the table is not in fault")
            if r == ["specs"]:
                if m == "POST":
                    self._auth("operator")
                    body = self._body()
                    return self._send(201, self._create_spec(body, name))
                items = sorted(lab.specs.values(), key=lambda s: s["id"])
                return self._page(items, q)
            if len(r) == 2 and r[0] == "specs":
                s = lab.specs.get(int(r[1]))
                if s is None:
                    raise Problem(404, "not-found", "Not found", f"no spec {r[1]}")
                if m == "DELETE":
                    self._auth("operator")
                    if any(x["spec_id"] == s["id"] for x in lab.runs.values()):
                        raise Problem(409, "conflict", "Spec in use", f"spec {s['id']} is used by runs")
                    del lab.specs[s["id"]]
                    return self._send(204)
                return self._send(200, s)
            if r == ["identifications"]:
                if m == "POST":
                    self._auth("operator")
                    body = self._body()
                    lab.busy()
                    req = {"blocks": 16, "block_duration_s": 20.0, "band_hz": [0.1, 100.0], "amplitude_v": 0.02,
                           "estimator": "h1", "duty_cycle": 0.5, "simulation": {"noise": False, "seed": 1}}
                    req.update(body)
                    i = {"id": lab.next_id("ident"), "status": "queued", "created_at": now(), "created_by": name,
                         "started_at": None, "finished_at": None, "request": req, "approved": False,
                         "approvals": [], "hydraulic_parameters": None, "quality": None, "error": None}
                    lab.idents[i["id"]] = i
                    lab.start_job("identification", i, req["blocks"] * req["block_duration_s"])
                    return self._send(202, i)
                return self._page(sorted(lab.idents.values(), key=lambda s: s["id"]), q)
            if len(r) >= 2 and r[0] == "identifications":
                i = lab.idents.get(int(r[1]))
                if i is None:
                    raise Problem(404, "not-found", "Not found", f"no identification {r[1]}")
                if len(r) == 2:
                    return self._send(200, i)
                if r[2] == "approve" and m == "POST":
                    self._auth("engineer")
                    if i["status"] != "completed":
                        raise Problem(409, "conflict", "Not completed", f"identification {i['id']} is {i['status']}")
                    for other in lab.idents.values():
                        if other["approved"]:
                            other["approved"] = False
                            other["approvals"][-1]["superseded_at"] = now()
                    i["approved"] = True
                    i["approvals"].append({"approved_by": name, "approved_at": now(), "superseded_at": None})
                    lab.approved = i["id"]
                    return self._send(200, i)
                if r[2] == "frf":
                    if i["status"] != "completed":
                        raise Problem(409, "conflict", "Not completed", f"identification {i['id']} is {i['status']}")
                    return self._send(200, self._frf(int(q.get("decimate", 1))))
            if r == ["runs"]:
                if m == "POST":
                    self._auth("operator")
                    body = self._body()
                    spec = lab.specs.get(int(body.get("spec_id", 0)))
                    if spec is None:
                        raise Problem(404, "not-found", "Not found", f"no spec {body.get('spec_id')}")
                    lab.busy()
                    ident = body.get("identification_id", lab.approved)
                    if ident is None:
                        raise Problem(409, "conflict", "No approved identification",
                                      "approve an identification first")
                    sim = body.get("simulation") or {"noise": False, "seed": 1}
                    rid = lab.next_id("run")
                    level = spec["spec"].get("level_db", 0)
                    lab.signals[rid] = make_signals(spec["spec"], level, sim.get("noise"))
                    run = {"id": rid, "status": "queued", "spec_id": spec["id"], "identification_id": ident,
                           "level_db": level, "created_at": now(), "started_at": None, "finished_at": None,
                           "created_by": name, "request": body, "progress": 0.0, "metrics": None,
                           "abort_reason": None, "abort_detail": None, "abort_time_s": None}
                    lab.runs[rid] = run
                    lab.start_job("run", run, spec["reference_summary"]["duration_s"])
                    return self._send(202, run)
                items = sorted(lab.runs.values(), key=lambda s: -s["id"])
                if "spec_id" in q:
                    items = [x for x in items if x["spec_id"] == int(q["spec_id"])]
                return self._page([{k: v for k, v in x.items() if not k.startswith("_")} for x in items], q)
            if len(r) >= 2 and r[0] == "runs":
                run = lab.runs.get(int(r[1]))
                if run is None:
                    raise Problem(404, "not-found", "Not found", f"no run {r[1]}")
                if len(r) == 2:
                    return self._send(200, {k: v for k, v in run.items() if not k.startswith("_")})
                if r[2] == "abort" and m == "POST":
                    self._auth("operator")
                    if run["status"] not in ("queued", "running"):
                        raise Problem(409, "conflict", "Run not active", f"run {run['id']} is {run['status']}")
                    run["_abort"] = True
                    return self._send(202, {k: v for k, v in run.items() if not k.startswith("_")})
                if r[2] == "signals":
                    if run["status"] in ("queued", "running"):
                        raise Problem(409, "conflict", "Run not finished", "wait for the run to finish")
                    s = lab.signals[run["id"]]
                    names = (q.get("names") or "aref,a,err,x,dp,ysp,u").split(",")
                    for nm in names:
                        if nm not in s:
                            raise Problem(400, "bad-request", "Unknown signal", f"unknown signal {nm}",
                                          [{"field": "query.names", "message": nm}])
                    dec = int(q.get("decimate", 1))
                    if q.get("format") == "csv":
                        cols = [s["t"][::dec]] + [s[nm][::dec] for nm in names]
                        text = ",".join(["t_s"] + names) + "\n" + "\n".join(
                            ",".join(f"{v:.9g}" for v in row) for row in zip(*cols)) + "\n"
                        return self._send(200, text.encode(), "text/csv")
                    return self._send(200, {"dt_s": DT * dec, "names": names,
                                            "signals": {nm: s[nm][::dec].tolist() for nm in names}})
        raise Problem(404, "not-found", "Not found", f"no route {m} {path}")

    def _table(self):
        lab = self.lab
        return {"state": lab.state, "plant": "simulated", "pace": "fast", "current_job": lab.current,
                "approved_identification_id": lab.approved, "fault": None,
                "loop": {"cycles": 1000, "overruns": 0, "compute_us": {"p50": 3.1, "p99": 5.2, "max": 20.0},
                         "lateness_us": {"p50": 0.0, "p99": 0.0, "max": 0.0}}}

    def _page(self, items, q):
        limit, offset = int(q.get("limit", 50)), int(q.get("offset", 0))
        return self._send(200, {"items": items[offset:offset + limit], "total": len(items), "limit": limit,
                                "offset": offset})

    def _create_spec(self, body, who):
        lab = self.lab
        errors = []
        if not isinstance(body.get("name"), str):
            errors.append({"field": "/name", "message": "required string"})
        ref = body.get("reference") or {}
        if ref.get("kind") not in ("random", "sine_sweep", "record"):
            errors.append({"field": "/reference/kind", "message": f"unknown kind {ref.get('kind')!r}"})
        band = ref.get("band_hz")
        if band and band[1] > 5000:
            errors.append({"field": "/reference/band_hz/1",
                           "message": f"{band[1]} Hz is above the Nyquist frequency 5000 Hz"})
        if errors:
            raise Problem(422, "validation", "Invalid specification", errors[0]["message"], errors)
        norm = json.loads(json.dumps(body))
        norm.setdefault("level_db", 0)
        norm.setdefault("acceptance", {"accel_error_rms_m_s2": 0.2, "abort_accel_error_rms_m_s2": 2.0})
        if ref["kind"] == "record":
            dur = 4.0
        else:
            dur = float(ref.get("duration_s", 2.0))
        norm["reference"].setdefault("duration_s", dur)
        sid = lab.next_id("spec")
        s = {"id": sid, "status": "created", "name": body["name"], "created_at": now(), "created_by": who,
             "spec": norm, "reference_summary": {"duration_s": dur, "dt_s": DT, "samples": int(dur / DT),
                                                 "peak_accel_m_s2": ref.get("peak_accel_m_s2", 5.0),
                                                 "rms_accel_m_s2": 1.0, "peak_velocity_m_s": 0.1,
                                                 "peak_displacement_m": 0.01}}
        lab.specs[sid] = s
        return s

    def _frf(self, dec):
        f = np.arange(0, 100.01, 0.05)[::dec]
        s = 2j * np.pi * f
        af = 1.0 / 4000 * (s ** 2 + 2 * 0.05 * 40 * s + 1600) / (s ** 2 + 2 * 0.05 * 70 * s + 4900)
        frf = af / np.where(s == 0, 1e-9, s)
        iff = 1 / frf
        c = lambda z: {"re": z.real.tolist(), "im": z.imag.tolist()}
        return {"freq_hz": f.tolist(), "af": c(af), "frf": c(frf), "if": c(iff), "voltage_frf": c(af * 1e5),
                "coherence": (0.99 - 0.5 * np.exp(-f)).tolist(),
                "units": {"af": "(m/s^2)/N", "frf": "(m/s^2)/(N/s)", "if": "(N/s)/(m/s^2)", "voltage_frf": "(m/s^2)/V"}}

    def _static(self, path):
        root = self.lab.static_dir
        if root is None:
            raise Problem(404, "not-found", "Not found", path)
        rel = path.lstrip("/") or "index.html"
        if rel.startswith("static/"):
            target = (root / "node_modules" / rel[len("static/"):]).resolve()
        else:
            target = (root / rel).resolve()
        if not target.is_file() or not str(target).startswith(str(root.resolve())):
            raise Problem(404, "not-found", "Not found", path)
        ctype = {".html": "text/html", ".js": "text/javascript", ".mjs": "text/javascript",
                 ".css": "text/css", ".svg": "image/svg+xml", ".png": "image/png"}.get(target.suffix, "application/octet-stream")
        return self._send(200, target.read_bytes(), ctype + ("; charset=utf-8" if ctype.startswith("text") else ""))

    # ---- minimal RFC 6455 server side (text frames out, client frames read and ignored)
    def _websocket(self, q):
        key = self.headers.get("Sec-WebSocket-Key")
        if not key or "websocket" not in (self.headers.get("Upgrade") or "").lower():
            raise Problem(400, "bad-request", "WebSocket upgrade required", "")
        accept = base64.b64encode(hashlib.sha1((key + "258EAFA5-E914-47DA-95CA-C5AB0DC85B11").encode()).digest())
        self.send_response(101)
        self.send_header("Upgrade", "websocket")
        self.send_header("Connection", "Upgrade")
        self.send_header("Sec-WebSocket-Accept", accept.decode())
        self.end_headers()
        self.wfile.flush()
        q_out: queue.Queue = queue.Queue(maxsize=64)
        rate = float(q.get("rate_hz", 1000))
        self._ws_send(json.dumps({"type": "hello", "rate_hz": rate, "frame_rate_hz": 25}))
        self._ws_send(json.dumps({"type": "state", "state": self.lab.state, "job": self.lab.current}))
        self.lab.clients.append(q_out)
        self.connection.settimeout(0.05)
        try:
            while True:
                try:
                    hdr = self.connection.recv(2)
                    if not hdr:
                        return
                    op = hdr[0] & 0x0F
                    ln = hdr[1] & 0x7F
                    if ln == 126:
                        ln = struct.unpack(">H", self._recvn(2))[0]
                    elif ln == 127:
                        ln = struct.unpack(">Q", self._recvn(8))[0]
                    self._recvn(4 + ln)
                    if op == 8:
                        self._ws_send(b"", opcode=8)
                        return
                except socket.timeout:
                    pass
                try:
                    while True:
                        self._ws_send(q_out.get_nowait())
                except queue.Empty:
                    pass
                except OSError:
                    return
        finally:
            self.lab.clients.remove(q_out)
            self.close_connection = True

    def _recvn(self, n):
        buf = b""
        self.connection.settimeout(2)
        while len(buf) < n:
            chunk = self.connection.recv(n - len(buf))
            if not chunk:
                raise OSError("closed")
            buf += chunk
        self.connection.settimeout(0.05)
        return buf

    def _ws_send(self, text, opcode=1):
        data = text.encode() if isinstance(text, str) else text
        n = len(data)
        head = bytes([0x80 | opcode])
        if n < 126:
            head += bytes([n])
        elif n < 65536:
            head += bytes([126]) + struct.pack(">H", n)
        else:
            head += bytes([127]) + struct.pack(">Q", n)
        self.connection.sendall(head + data)


def serve(port: int, data_dir: Path, static_dir: Path | None = None):
    lab = Lab(data_dir, static_dir)
    handler = type("H", (Handler,), {"lab": lab})
    httpd = ThreadingHTTPServer(("127.0.0.1", port), handler)
    httpd.daemon_threads = True
    return httpd


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--port", type=int, default=8099)
    ap.add_argument("--data-dir", default="/tmp/shakelab-fake")
    ap.add_argument("--static", default=str(Path(__file__).resolve().parents[2] / "web"))
    a = ap.parse_args()
    httpd = serve(a.port, Path(a.data_dir), Path(a.static))
    print(f"fake ShakeLab on http://127.0.0.1:{httpd.server_address[1]} token in {a.data_dir}/engineer.token",
          flush=True)
    httpd.serve_forever()
