"""WebSocket helpers of the telemetry tests: asyncio watchers that keep every message with its
arrival time, and a raw-socket client that completes the handshake and then never reads."""

from __future__ import annotations

import asyncio
import base64
import json
import os
import socket
import struct
import sys
import time
from pathlib import Path

import websockets

# Every message a telemetry test receives is checked against the OpenAPI document's
# TelemetryMessage schema (tests/integration/contract.py), as every HTTP response is.
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "integration"))
import contract  # noqa: E402


class Watcher:
    """One reading client. ``messages`` holds (monotonic arrival time, raw text)."""

    def __init__(self, base_url: str, token: str, rate_hz: float = 1000):
        self.url = f"{base_url}?rate_hz={rate_hz}"
        self.token = token
        self.messages: list[tuple[float, str]] = []
        self.connected = asyncio.Event()

    async def run(self, stop: asyncio.Event, leave_after_s: float | None = None):
        async with websockets.connect(self.url, extra_headers=[("Authorization", f"Bearer {self.token}")],
                                      max_size=16 * 1024 * 1024, ping_interval=None,
                                      max_queue=None) as ws:
            self.connected.set()
            t_end = None if leave_after_s is None else time.monotonic() + leave_after_s
            while not stop.is_set():
                timeout = 0.1 if t_end is None else max(0.0, min(0.1, t_end - time.monotonic()))
                if t_end is not None and time.monotonic() >= t_end:
                    return
                try:
                    text = await asyncio.wait_for(ws.recv(), timeout)
                except asyncio.TimeoutError:
                    continue
                self.messages.append((time.monotonic(), text))

    def parsed(self) -> list[tuple[float, dict]]:
        return [(t, contract.check_telemetry_message(m)) for t, m in self.messages]

    def job_frames(self, job_type: str, job_id: int) -> list[tuple[float, dict]]:
        return [(t, m) for t, m in self.parsed()
                if m.get("type") == "frame" and isinstance(m.get("job"), dict)
                and m["job"].get("type") == job_type and m["job"].get("id") == job_id]

    def events(self) -> list[dict]:
        return [m for _, m in self.parsed() if m.get("type") == "event"]

    def states(self) -> list[dict]:
        return [m for _, m in self.parsed() if m.get("type") == "state"]


def concatenated(frames: list[tuple[float, dict]], name: str) -> list[float]:
    out: list[float] = []
    for _, f in frames:
        out.extend(f["samples"][name])
    return out


class StalledClient:
    """Handshakes over a socket with a tiny receive buffer, then reads nothing until drain()."""

    def __init__(self, port: int, token: str, rate_hz: float = 1000):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        self.sock.connect(("127.0.0.1", port))
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall((f"GET /api/v1/telemetry?rate_hz={rate_hz} HTTP/1.1\r\n"
                           f"Host: 127.0.0.1:{port}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
                           f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n"
                           f"Authorization: Bearer {token}\r\n\r\n").encode())
        self.buf = b""
        while b"\r\n\r\n" not in self.buf:
            chunk = self.sock.recv(1)  # byte by byte: leave the first messages in the kernel
            assert chunk, "connection closed during the handshake"
            self.buf += chunk
        status = self.buf.split(b"\r\n", 1)[0]
        assert b" 101 " in status, status
        self.buf = b""

    def _read_exact(self, n: int) -> bytes:
        while len(self.buf) < n:
            chunk = self.sock.recv(65536)
            if not chunk:
                raise ConnectionError("closed")
            self.buf += chunk
        out, self.buf = self.buf[:n], self.buf[n:]
        return out

    def drain(self, duration_s: float) -> list[dict]:
        """Reads text messages for duration_s and returns them parsed."""
        out = []
        msg = b""
        t_end = time.monotonic() + duration_s
        self.sock.settimeout(1.0)
        while time.monotonic() < t_end:
            try:
                b0, b1 = self._read_exact(2)
                n = b1 & 0x7F
                if n == 126:
                    n = struct.unpack("!H", self._read_exact(2))[0]
                elif n == 127:
                    n = struct.unpack("!Q", self._read_exact(8))[0]
                payload = self._read_exact(n)  # server frames are not masked
            except (socket.timeout, ConnectionError):
                break
            # Beast fragments long messages: text opcode, then continuations up to FIN.
            opcode = b0 & 0x0F
            if opcode == 1:
                msg = payload
            elif opcode == 0:
                msg += payload
            else:
                continue
            if b0 & 0x80:
                out.append(contract.check_telemetry_message(msg))
        return out

    def close(self):
        self.sock.close()
