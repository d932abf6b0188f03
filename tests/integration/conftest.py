"""Fixtures of the HTTP integration tests: the real `shakelab` binary on a free loopback port.

The binary comes from $SHAKELAB_BIN (ctest sets it to the built target), else
build/server/shakelab relative to the repository root. Every server gets its own temporary data
directory, is started with --port 0 --port-file and --pace fast, and is stopped with SIGTERM
(SIGKILL if it does not stop) at the end of its fixture.
"""

import json
import os
import signal
import sqlite3
import subprocess
import time
from pathlib import Path

import pytest
import requests

import contract

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "tests" / "data"

# Every response of the suite is checked against the OpenAPI document (contract.py).
contract.install()

# Small jobs keep the suite fast: a 4 x 5 s identification takes about 1.5 s in fast pace.
SMALL_IDENT = {"blocks": 4, "block_duration_s": 5, "band_hz": [0.1, 100], "amplitude_v": 0.02,
               "estimator": "h1", "duty_cycle": 0.5, "simulation": {"noise": False, "seed": 1}}


def random_spec(name="short-random", duration_s=2.0, peak=5.0, seed=1, band=(1.0, 40.0),
                acceptance=0.5, abort=5.0, level_db=0.0, controller=None):
    return {"name": name,
            "reference": {"kind": "random", "band_hz": list(band), "duration_s": duration_s,
                          "peak_accel_m_s2": peak, "seed": seed, "window": "hann"},
            "controller": controller or {"kind": "fl_tvc",
                                         "tvc_gains": {"kd": 1, "kv": 0.5, "ka": 0.25}},
            "acceptance": {"accel_error_rms_m_s2": acceptance,
                           "abort_accel_error_rms_m_s2": abort},
            "level_db": level_db}


def binary() -> Path:
    b = os.environ.get("SHAKELAB_BIN")
    p = Path(b) if b else REPO / "build" / "server" / "shakelab"
    if not p.is_file():
        pytest.exit(f"shakelab binary not found at {p} (set SHAKELAB_BIN)", returncode=2)
    return p


class Server:
    """One running `shakelab serve` process and a small client bound to it."""

    def __init__(self, data_dir: Path, config: dict | None = None, pace: str = "fast",
                 log_level: str = "warn", extra_args: tuple = ()):
        self.data_dir = Path(data_dir)
        self.extra_args = list(extra_args)
        self.data_dir.mkdir(parents=True, exist_ok=True)
        self.config_file = None
        if config is not None:
            self.config_file = self.data_dir / "test-config.json"
            self.config_file.write_text(json.dumps(config))
        self.pace = pace
        self.log_level = log_level
        self.proc = None
        self.port = None
        self.tokens = {}

    # -- process
    def start(self, timeout_s=20.0):
        port_file = self.data_dir / "port"
        if port_file.exists():
            port_file.unlink()
        args = [str(binary()), "serve", "--port", "0", "--port-file", str(port_file),
                "--data-dir", str(self.data_dir), "--pace", self.pace, "--log-level", self.log_level]
        if self.config_file:
            args += ["--config", str(self.config_file)]
        args += self.extra_args
        self.log = open(self.data_dir / "server.log", "ab")
        self.proc = subprocess.Popen(args, stdout=self.log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"shakelab exited with {self.proc.returncode}: "
                                   + (self.data_dir / "server.log").read_text()[-2000:])
            text = port_file.read_text() if port_file.exists() else ""
            if text.endswith("\n"):
                self.port = int(text)
                try:
                    if requests.get(self.url("/api/v1/health"), timeout=2).status_code == 200:
                        break
                except requests.ConnectionError:
                    pass
            time.sleep(0.05)
        else:
            raise RuntimeError("shakelab did not answer /api/v1/health in time")
        self.tokens["engineer"] = (self.data_dir / "engineer.token").read_text().strip()
        return self

    def stop(self):
        if self.proc and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        if self.proc:
            self.log.close()
        self.proc = None

    def crash(self):
        """SIGKILL: no shutdown code runs, as in a power cut of the host."""
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait()
        self.log.close()
        self.proc = None

    def token(self, role: str) -> str:
        if role not in self.tokens:
            out = subprocess.run([str(binary()), "token", "create", "--role", role, "--name",
                                  f"test-{role}", "--data-dir", str(self.data_dir)],
                                 check=True, capture_output=True, text=True)
            self.tokens[role] = out.stdout.strip().splitlines()[-1]
        return self.tokens[role]

    # -- HTTP
    def url(self, path: str) -> str:
        return f"http://127.0.0.1:{self.port}{path}"

    def request(self, method, path, role="engineer", token=None, **kw):
        headers = kw.pop("headers", {})
        if token is None and role is not None:
            token = self.token(role)
        if token is not None:
            headers.setdefault("Authorization", f"Bearer {token}")
        return requests.request(method, self.url(path), headers=headers, timeout=30, **kw)

    def get(self, path, **kw):
        return self.request("GET", path, **kw)

    def post(self, path, body=None, **kw):
        if body is not None:
            kw["json"] = body
        return self.request("POST", path, **kw)

    def delete(self, path, **kw):
        return self.request("DELETE", path, **kw)

    # -- workflow helpers
    def wait_status(self, path, statuses, timeout_s=60.0):
        deadline = time.monotonic() + timeout_s
        while True:
            r = self.get(path)
            assert r.status_code == 200, r.text
            j = r.json()
            if j["status"] in statuses:
                return j
            if time.monotonic() > deadline:
                raise AssertionError(f"{path} still {j['status']} after {timeout_s} s")
            time.sleep(0.05)

    def wait_table(self, states, timeout_s=30.0):
        deadline = time.monotonic() + timeout_s
        while True:
            j = self.get("/api/v1/table").json()
            if j["state"] in states:
                return j
            if time.monotonic() > deadline:
                raise AssertionError(f"table still {j['state']} after {timeout_s} s")
            time.sleep(0.05)

    def create_spec(self, spec, role="operator"):
        r = self.post("/api/v1/specs", spec, role=role)
        assert r.status_code == 201, r.text
        return r.json()

    def identify(self, body=None, approve=True):
        r = self.post("/api/v1/identifications", body or SMALL_IDENT, role="operator")
        assert r.status_code == 202, r.text
        ident = self.wait_status(f"/api/v1/identifications/{r.json()['id']}",
                                 {"completed", "aborted", "failed", "interrupted"})
        assert ident["status"] == "completed", ident
        if approve:
            a = self.post(f"/api/v1/identifications/{ident['id']}/approve", role="engineer")
            assert a.status_code == 200, a.text
        return ident

    def run(self, spec_id, wait=True, **extra):
        body = {"spec_id": spec_id, "simulation": {"noise": False, "seed": 1}, **extra}
        r = self.post("/api/v1/runs", body, role="operator")
        assert r.status_code == 202, r.text
        if not wait:
            return r.json()
        return self.wait_status(f"/api/v1/runs/{r.json()['id']}",
                                {"completed", "aborted", "failed", "interrupted"})

    def db(self):
        return sqlite3.connect(f"file:{self.data_dir / 'shakelab.db'}?mode=ro", uri=True)


@pytest.fixture
def make_server(tmp_path):
    """Factory of servers stopped at the end of the test: make_server(config=..., subdir=...)."""
    started = []

    def make(config=None, subdir="data", pace="fast", log_level="warn", extra_args=()):
        s = Server(tmp_path / subdir, config=config, pace=pace, log_level=log_level,
                   extra_args=extra_args).start()
        started.append(s)
        return s

    yield make
    for s in started:
        s.stop()


@pytest.fixture(scope="session")
def lab(tmp_path_factory):
    """A shared server with an approved small identification. Tests that leave the table other
    than idle (runs in flight, faults) use their own server from make_server instead."""
    s = Server(tmp_path_factory.mktemp("shared")).start()
    s.identify()
    yield s
    s.stop()


def assert_problem(r, status, slug, field=None):
    """Status, RFC 7807 content type and body, type slug and (optionally) the field pointer."""
    assert r.status_code == status, f"{r.status_code} {r.text}"
    assert r.headers["Content-Type"].startswith("application/problem+json"), r.headers
    p = r.json()
    assert p["status"] == status
    assert p["type"] == f"https://shakelab.dev/problems/{slug}", p
    assert isinstance(p.get("title"), str) and p["title"]
    if field is not None:
        fields = [e["field"] for e in p.get("errors", [])]
        assert field in fields, p
    return p
