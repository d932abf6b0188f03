"""Fixtures: a REAL ShakeLab server (binary from env SHAKELAB_BIN, default build/server/shakelab)
started in fast mode on a free loopback port (--port 0 --port-file) with a temporary data dir.

SHAKELAB_FAKE_SERVER=1 swaps in tests/fake_server.py (development only, while no binary exists).
"""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

PY_ROOT = Path(__file__).resolve().parents[1]          # clients/python
REPO = PY_ROOT.parents[1]
sys.path.insert(0, str(PY_ROOT))

from shakelab import Client  # noqa: E402

BIN = Path(os.environ.get("SHAKELAB_BIN", REPO / "build" / "server" / "shakelab"))
FAKE = os.environ.get("SHAKELAB_FAKE_SERVER") == "1"

SHORT_SPEC = {
    "name": "pytest-short-random",
    "reference": {"kind": "random", "band_hz": [1, 80], "duration_s": 2, "peak_accel_m_s2": 10,
                  "seed": 3, "window": "hann"},
    "controller": {"kind": "fl_tvc", "tvc_gains": {"kd": 3, "kv": 2, "ka": 1}},
    "acceptance": {"accel_error_rms_m_s2": 0.5, "abort_accel_error_rms_m_s2": 3.0},
    "level_db": 0,
}
SMALL_IDENT = {"blocks": 4, "block_duration_s": 4, "band_hz": [0.5, 100], "amplitude_v": 0.02,
               "estimator": "h1", "duty_cycle": 0.5, "simulation": {"noise": False, "seed": 1}}


class Server:
    """A running server: ``url``, ``token`` (engineer), ``data_dir``; ``client()`` makes a Client."""

    def __init__(self, data_dir: Path, extra_args=(), config: dict | None = None):
        self.data_dir = data_dir
        self.log_path = data_dir / "server.log"
        self.proc = None
        self._fake = None
        if FAKE:
            sys.path.insert(0, str(Path(__file__).parent))
            import fake_server

            self._fake = fake_server.serve(0, data_dir, REPO / "clients" / "web")
            threading.Thread(target=self._fake.serve_forever, daemon=True).start()
            self.port = self._fake.server_address[1]
        else:
            if not BIN.exists():
                pytest.fail(f"server binary {BIN} not found: build it (scripts/build) or set SHAKELAB_BIN")
            port_file = data_dir / "port"
            args = [str(BIN), "serve", "--port", "0", "--port-file", str(port_file),
                    "--data-dir", str(data_dir), "--pace", "fast", "--log-level", "info", *extra_args]
            if config is not None:
                import json

                cfg = data_dir / "config.json"
                cfg.write_text(json.dumps(config))
                args += ["--config", str(cfg)]
            self.log = open(self.log_path, "w")
            self.proc = subprocess.Popen(args, stdout=self.log, stderr=subprocess.STDOUT, cwd=str(REPO))
            deadline = time.monotonic() + 30
            while not (port_file.exists() and port_file.read_text().strip()):
                if self.proc.poll() is not None or time.monotonic() > deadline:
                    self.stop()
                    pytest.fail(f"server did not start (rc {self.proc.returncode}):\n{self.log_path.read_text()}")
                time.sleep(0.05)
            self.port = int(port_file.read_text().strip())
        self.url = f"http://127.0.0.1:{self.port}"
        deadline = time.monotonic() + 30
        token_file = data_dir / "engineer.token"
        while True:
            try:
                Client(self.url, token="x", timeout_s=2).health()
                if token_file.exists() and token_file.read_text().strip():
                    break
            except Exception:
                pass
            if time.monotonic() > deadline:
                pytest.fail(f"server at {self.url} not healthy:\n{self.tail()}")
            time.sleep(0.05)
        self.token = token_file.read_text().strip().splitlines()[0]

    def client(self, token: str | None = None, timeout_s: float = 10) -> Client:
        return Client(self.url, token or self.token, timeout_s)

    def create_token(self, role: str) -> str:
        if FAKE:
            return {"viewer": "viewer-token", "operator": "operator-token", "engineer": self.token}[role]
        out = subprocess.run([str(BIN), "token", "create", "--role", role, "--name", f"pytest-{role}",
                              "--data-dir", str(self.data_dir)], capture_output=True, text=True, timeout=30)
        assert out.returncode == 0, out.stderr
        lines = [l.strip() for l in out.stdout.splitlines() if l.strip()]
        # The token is printed once; take the line that looks like one (long, no spaces).
        cands = [l for l in lines if " " not in l and len(l) >= 16]
        assert cands, f"no token in output: {out.stdout!r}"
        return cands[-1]

    def env(self) -> dict:
        """Environment for subprocesses (CLI, examples) pointed at this server."""
        env = dict(os.environ)
        env.update(SHAKELAB_URL=self.url, SHAKELAB_TOKEN=self.token,
                   PYTHONPATH=str(PY_ROOT) + os.pathsep + env.get("PYTHONPATH", ""))
        return env

    def tail(self, n=4000) -> str:
        try:
            return self.log_path.read_text()[-n:]
        except OSError:
            return ""

    def stop(self):
        if self._fake is not None:
            self._fake.shutdown()
            self._fake = None
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5)
        if self.proc is not None:
            self.log.close()


@pytest.fixture(scope="session")
def server(tmp_path_factory):
    s = Server(tmp_path_factory.mktemp("shakelab-data"))
    yield s
    s.stop()


@pytest.fixture
def client(server):
    c = server.client()
    settle(c)
    yield c
    settle(c)
    c.close()


def settle(c: Client, timeout_s: float = 120):
    """Leave the table idle for the next test: wait out a job, clear a fault."""
    deadline = time.monotonic() + timeout_s
    while True:
        t = c.table()
        if t.get("state") == "fault":
            c.reset_table()
            continue
        if not t.get("current_job"):
            return t
        if time.monotonic() > deadline:
            raise AssertionError(f"table still busy: {t}")
        time.sleep(0.1)


@pytest.fixture(scope="session")
def approved_ident(server):
    """A small completed and approved identification (4 blocks x 4 s), made once per session."""
    c = server.client()
    settle(c)
    ident = c.wait(c.start_identification(SMALL_IDENT), timeout_s=300)
    assert ident.status == "completed", (ident, server.tail())
    ident = c.approve_identification(ident.id)
    c.close()
    return ident


@pytest.fixture(scope="session")
def short_spec(server):
    c = server.client()
    s = c.create_spec(SHORT_SPEC)
    c.close()
    return s


@pytest.fixture(scope="session")
def completed_run(server, approved_ident, short_spec):
    c = server.client()
    settle(c)
    run = c.wait(c.start_run(short_spec.id), timeout_s=300)
    assert run.status == "completed", (run, server.tail())
    c.close()
    return run


def run_cli(server, *args, timeout=300, check=True):
    """Run ``python3 -m shakelab ARGS`` against ``server``; returns CompletedProcess."""
    p = subprocess.run([sys.executable, "-m", "shakelab", "--url", server.url, *map(str, args)],
                       capture_output=True, text=True, timeout=timeout, env=server.env(), cwd=str(PY_ROOT))
    if check and p.returncode != 0:
        raise AssertionError(f"shakelab {' '.join(map(str, args))} -> {p.returncode}\n"
                             f"stdout:\n{p.stdout}\nstderr:\n{p.stderr}\nserver:\n{server.tail()}")
    return p
