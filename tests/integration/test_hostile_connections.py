"""Connection abuse (issue 11): slowloris, many idle connections, the connection cap and a
misbehaving WebSocket client. Through each the server keeps answering /health and a run in
progress completes."""

import os
import resource
import socket
import struct
import time

from conftest import SMALL_IDENT, random_spec
from hostile_client import check_refusal, request_bytes, send_raw


def fd_room(want):
    """Raises this process's descriptor limit towards `want` and returns how many sockets fit
    (the server inherits the raised limit too)."""
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    if soft < want and (hard == resource.RLIM_INFINITY or hard > soft):
        soft = want if hard == resource.RLIM_INFINITY else min(want, hard)
        resource.setrlimit(resource.RLIMIT_NOFILE, (soft, hard))
    return soft - 100


def health_ok(s):
    a = send_raw(s.port, request_bytes(target=b"/api/v1/health"), timeout_s=10)
    return a is not None and a.status == 200


def open_sockets(port, n):
    out = []
    for _ in range(n):
        out.append(socket.create_connection(("127.0.0.1", port), timeout=10))
    return out


def test_slowloris_and_idle_connections_do_not_starve_the_server(make_server):
    room = fd_room(1400)
    s = make_server(config={"server": {"request_timeout_s": 2}})
    s.identify(SMALL_IDENT)
    run = s.run(s.create_spec(random_spec(name="long", duration_s=60.0))["id"], wait=False)
    slow = open_sockets(s.port, 200)
    for k in slow:
        k.sendall(b"GET /api/v1/health HTTP/1.1\r\nHost: x\r\n")
    # 200 + 700 stay below server.max_connections (1024): each health check gets a slot.
    idle = open_sockets(s.port, min(700, room - 200))
    for _ in range(3):  # a header byte a second: each stays "in progress"
        for k in slow:
            k.sendall(b"X")
        assert health_ok(s)
        time.sleep(1.0)
    # After request_timeout_s the server has dropped the slow clients (answer or close).
    time.sleep(2.5)
    dropped = 0
    for k in slow:
        k.settimeout(0.5)
        try:
            data = k.recv(4096)
            dropped += data == b"" or data.startswith(b"HTTP/1.1 4")
        except (ConnectionResetError, BrokenPipeError):
            dropped += 1
        except socket.timeout:
            pass
    for k in slow + idle:
        k.close()
    assert dropped == len(slow), f"{dropped} of {len(slow)} slow clients dropped"
    assert health_ok(s)
    assert s.wait_status(f"/api/v1/runs/{run['id']}", {"completed", "aborted", "failed",
                                                       "interrupted"})["status"] == "completed"


def test_connection_cap_refuses_with_503(make_server):
    s = make_server(config={"server": {"max_connections": 16}})
    held = []
    for _ in range(16):  # make sure each is accepted before counting on the next refusal
        for attempt in range(20):
            k = socket.create_connection(("127.0.0.1", s.port), timeout=10)
            k.sendall(b"GET /api/v1/health HTTP/1.1\r\nHost: x\r\n\r\n")
            reply = k.recv(4096)
            if reply.startswith(b"HTTP/1.1 200"):
                break
            # The start-up probe's connection may not be closed on the server's side yet (seen
            # once under load): it still counts against the cap for a moment.
            assert reply.startswith(b"HTTP/1.1 503"), reply
            k.close()
            time.sleep(0.1)
        else:
            raise AssertionError("16 connections were never accepted")
        held.append(k)
    a = send_raw(s.port, request_bytes(target=b"/api/v1/health"))
    p = check_refusal(a, {503})
    assert "max_connections" in p["detail"]
    for k in held:
        k.close()
    deadline = time.monotonic() + 10
    while not health_ok(s):
        assert time.monotonic() < deadline, "the server did not recover after the cap"
        time.sleep(0.1)


def ws_frame(opcode, payload, fin=True, masked=True, length=None):
    n = len(payload) if length is None else length
    b0 = (0x80 if fin else 0) | opcode
    if n < 126:
        head = struct.pack("!BB", b0, (0x80 if masked else 0) | n)
    elif n < 65536:
        head = struct.pack("!BBH", b0, (0x80 if masked else 0) | 126, n)
    else:
        head = struct.pack("!BBQ", b0, (0x80 if masked else 0) | 127, n)
    if not masked:
        return head + payload
    key = os.urandom(4)
    return head + key + bytes(c ^ key[i % 4] for i, c in enumerate(payload))


def ws_connect(s):
    k = socket.create_connection(("127.0.0.1", s.port), timeout=10)
    k.sendall(request_bytes(
        target=b"/api/v1/telemetry?token=" + s.token("viewer").encode(),
        headers={b"Upgrade": b"websocket", b"Connection": b"Upgrade",
                 b"Sec-WebSocket-Version": b"13",
                 b"Sec-WebSocket-Key": b"dGhlIHNhbXBsZSBub25jZQ=="}))
    head = b""
    while b"\r\n\r\n" not in head:
        head += k.recv(4096)
    assert head.startswith(b"HTTP/1.1 101"), head[:200]
    return k


def test_websocket_abuse(make_server):
    s = make_server()
    abuses = [
        ws_frame(0x2, os.urandom(1000)),                      # binary garbage
        ws_frame(0x1, b"\xff\xfe\xfd"),                       # text that is not UTF-8
        ws_frame(0x1, b"x" * 100, masked=False),              # client frames must be masked
        ws_frame(0x3, b"x"),                                  # reserved opcode
        ws_frame(0x9, b"p" * 200),                            # control frame over 125 bytes
        ws_frame(0x1, b"", length=1 << 40),                   # a 1 TB frame announced
        ws_frame(0x8, b"\x03\xe8" + b"\xff"),                 # close with invalid reason
        ws_frame(0x0, b"x"),                                  # continuation without a start
        b"\xc1\x80" + b"\x00" * 4,                            # RSV bits set
    ]
    for frame in abuses:
        k = ws_connect(s)
        try:
            k.sendall(frame)
            k.settimeout(5)
            while k.recv(65536):  # the server ends the connection (close frame, then EOF)
                pass
        except (ConnectionResetError, BrokenPipeError, socket.timeout):
            pass
        finally:
            k.close()
        assert health_ok(s)
    # A ping flood and a client that never reads: the server stays responsive.
    k = ws_connect(s)
    k.sendall(b"".join(ws_frame(0x9, b"p") for _ in range(20000)))
    assert health_ok(s)
    k.close()
    assert s.proc.poll() is None
