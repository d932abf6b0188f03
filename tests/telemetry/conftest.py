"""Fixtures for the telemetry tests over a real server: the binary from SHAKELAB_BIN (default
build/server/shakelab), started in fast mode on a free loopback port with a temporary data dir,
a small approved identification and the specs the tests run."""

from __future__ import annotations

import json
import os
import subprocess
import time
from pathlib import Path

import pytest
import requests

REPO = Path(__file__).resolve().parents[2]
BIN = Path(os.environ.get("SHAKELAB_BIN", REPO / "build" / "server" / "shakelab"))

# 2 s of band-limited random reference, FL+TVC (paper Section 3): the run the tests watch.
RUN_SPEC = {
    "name": "telemetry-random-2s",
    "reference": {"kind": "random", "band_hz": [1, 80], "duration_s": 2, "peak_accel_m_s2": 10,
                  "seed": 3, "window": "hann"},
    "controller": {"kind": "fl_tvc", "tvc_gains": {"kd": 3, "kv": 2, "ka": 1}},
    "acceptance": {"accel_error_rms_m_s2": 0.5, "abort_accel_error_rms_m_s2": 3.0},
    "level_db": 0,
}
# The same run with an abort threshold no controller meets: the rms interlock trips.
TRIP_SPEC = dict(RUN_SPEC, name="telemetry-trip",
                 acceptance={"accel_error_rms_m_s2": 1e-6, "abort_accel_error_rms_m_s2": 1e-6})
SMALL_IDENT = {"blocks": 4, "block_duration_s": 4, "band_hz": [0.5, 100], "amplitude_v": 0.02,
               "estimator": "h1", "duty_cycle": 0.5, "simulation": {"noise": False, "seed": 1}}
TERMINAL = {"completed", "aborted", "failed", "interrupted"}


class Server:
    def __init__(self, data_dir: Path, pace: str = "fast", config: dict | None = None):
        if not BIN.exists():
            pytest.fail(f"server binary {BIN} not found: build the shakelab target or set SHAKELAB_BIN")
        self.data_dir = data_dir
        port_file = data_dir / "port"
        self.log_path = data_dir / "server.log"
        self.log = open(self.log_path, "w")
        args = [str(BIN), "serve", "--port", "0", "--port-file", str(port_file), "--data-dir",
                str(data_dir), "--pace", pace, "--log-level", "info"]
        if config is not None:
            (data_dir / "config.json").write_text(json.dumps(config))
            args += ["--config", str(data_dir / "config.json")]
        self.proc = subprocess.Popen(
            args,
            stdout=self.log, stderr=subprocess.STDOUT, cwd=str(REPO))
        deadline = time.monotonic() + 30
        token_file = data_dir / "engineer.token"
        while not (port_file.exists() and port_file.read_text().strip() and token_file.exists()
                   and token_file.read_text().strip()):
            if self.proc.poll() is not None or time.monotonic() > deadline:
                self.stop()
                pytest.fail(f"server did not start:\n{self.log_path.read_text()[-4000:]}")
            time.sleep(0.05)
        self.port = int(port_file.read_text().strip())
        self.url = f"http://127.0.0.1:{self.port}"
        self.ws_base = f"ws://127.0.0.1:{self.port}/api/v1/telemetry"
        self.token = token_file.read_text().strip().splitlines()[0]
        self.http = requests.Session()
        self.http.headers["Authorization"] = f"Bearer {self.token}"

    def get(self, path: str, **params):
        r = self.http.get(self.url + path, params=params, timeout=30)
        assert r.status_code == 200, f"GET {path}: {r.status_code} {r.text}"
        return r.json()

    def post(self, path: str, body=None, expect=(200, 201, 202)):
        r = self.http.post(self.url + path, json=body, timeout=30)
        assert r.status_code in expect, f"POST {path}: {r.status_code} {r.text}"
        return r.json() if r.text else None

    def wait(self, kind: str, job_id: int, timeout_s: float = 120) -> dict:
        deadline = time.monotonic() + timeout_s
        while True:
            j = self.get(f"/api/v1/{kind}/{job_id}")
            if j["status"] in TERMINAL:
                return j
            assert time.monotonic() < deadline, f"{kind} {job_id} still {j['status']}"
            time.sleep(0.05)

    def wait_idle(self, timeout_s: float = 30):
        deadline = time.monotonic() + timeout_s
        while self.get("/api/v1/table")["state"] != "idle":
            assert time.monotonic() < deadline, "table never became idle"
            time.sleep(0.05)

    def start_run(self, spec_id: int, seed: int, pace: str | None = None) -> int:
        body = {"spec_id": spec_id, "simulation": {"noise": True, "seed": seed}}
        if pace:
            body["pace"] = pace
        self.wait_idle()
        return self.post("/api/v1/runs", body)["id"]

    def overruns(self) -> int:
        return int(self.get("/api/v1/table")["loop"]["overruns"])

    def stop(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5)
        self.log.close()


@pytest.fixture(scope="session")
def server(tmp_path_factory):
    s = Server(tmp_path_factory.mktemp("telemetry-data"))
    try:
        ident = s.post("/api/v1/identifications", SMALL_IDENT)["id"]
        assert s.wait("identifications", ident)["status"] == "completed"
        s.post(f"/api/v1/identifications/{ident}/approve")
        s.run_spec = s.post("/api/v1/specs", RUN_SPEC)["id"]
        s.trip_spec = s.post("/api/v1/specs", TRIP_SPEC)["id"]
        yield s
    finally:
        s.stop()
