"""The telemetry WebSocket at /api/v1/telemetry: auth, origin check, hello, frames of a run."""

import asyncio
import time

import pytest
import websockets

import contract

from conftest import random_spec


def ws_url(s, query=""):
    return f"ws://127.0.0.1:{s.port}/api/v1/telemetry{query}"


def refused_status(s, query="", headers=None, origin=None):
    async def go():
        try:
            async with websockets.connect(ws_url(s, query), extra_headers=headers or {},
                                          origin=origin, open_timeout=10):
                return 101
        except websockets.exceptions.InvalidStatusCode as e:
            return e.status_code
    return asyncio.run(go())


def test_401_without_or_with_bad_token(lab):
    assert refused_status(lab) == 401
    assert refused_status(lab, "?token=bad") == 401
    assert refused_status(lab, headers={"Authorization": "Bearer bad"}) == 401


def test_403_foreign_origin(lab):
    tok = lab.token("viewer")
    assert refused_status(lab, f"?token={tok}", origin="http://evil.example") == 403
    # The same request from the page's own origin is accepted: the origin was the refusal.
    assert refused_status(lab, f"?token={tok}", origin=f"http://127.0.0.1:{lab.port}") == 101


def _first_messages(lab, count, timeout_s=3.0):
    async def go():
        got = []
        async with websockets.connect(ws_url(lab, "?rate_hz=500"), open_timeout=10,
                                      extra_headers={"Authorization":
                                                     f"Bearer {lab.token('viewer')}"}) as ws:
            try:
                while len(got) < count:
                    got.append(contract.check_telemetry_message(await asyncio.wait_for(ws.recv(), timeout_s)))
            except asyncio.TimeoutError:
                pass
        return got
    return asyncio.run(go())


def test_hello_first(lab):
    hello = _first_messages(lab, 1)[0]
    assert hello["type"] == "hello"
    assert hello["rate_hz"] == pytest.approx(500)
    assert hello["frame_rate_hz"] == pytest.approx(25)


# Service::upgrade posts the state message right after start(); it must wait for the handshake
# and go out after hello (a race lost it before the session queued pre-handshake messages).
def test_state_follows_hello(lab):
    for _ in range(10):  # the race was per connection
        got = _first_messages(lab, 2)
        assert [m["type"] for m in got] == ["hello", "state"]
        assert got[1]["state"] == "idle"


def test_frames_during_a_realtime_run(make_server):
    s = make_server()
    s.identify()
    spec = s.create_spec(random_spec(name="rt", duration_s=1.5))

    async def go():
        async with websockets.connect(ws_url(s, f"?token={s.token('viewer')}&rate_hz=1000"),
                                      open_timeout=10) as ws:
            assert contract.check_telemetry_message(await ws.recv())["type"] == "hello"
            run = s.run(spec["id"], wait=False, pace="realtime")
            frames, events = [], []
            deadline = time.monotonic() + 20
            while time.monotonic() < deadline:
                m = contract.check_telemetry_message(await asyncio.wait_for(ws.recv(), 10))
                if m["type"] == "frame":
                    frames.append(m)
                elif m["type"] == "event":
                    events.append(m)
                    if m["event"] == "job_finished":
                        break
            return run, frames, events
    run, frames, events = asyncio.run(go())
    assert [e["event"] for e in events][:1] == ["job_started"]
    assert events[-1]["event"] == "job_finished"
    run_frames = [f for f in frames if f.get("job") and f["job"]["id"] == run["id"]]
    # 1.5 s of tracking plus fades at 25 frames/s: tens of frames, each 40 samples at 1 kHz.
    assert len(run_frames) >= 20, len(run_frames)
    f = run_frames[len(run_frames) // 2]
    assert f["dt_s"] == pytest.approx(1e-3)
    assert set(f["samples"]) >= {"aref", "a", "err", "x", "dp", "ysp", "u"}
    n = len(f["samples"]["a"])
    assert n > 0 and all(len(v) == n for v in f["samples"].values())
    seqs = [x["seq"] for x in frames]
    assert seqs == sorted(seqs) and len(set(seqs)) == len(seqs)
    # The frames carry the run's motion: some nonzero reference acceleration.
    assert max(abs(v) for x in run_frames for v in x["samples"]["aref"]) > 0.5
    assert s.wait_status(f"/api/v1/runs/{run['id']}", {"completed", "aborted"})["status"] \
        == "completed"
