"""Telemetry over the WebSocket: the sync iterator and the async generator see a run's frames
(numpy samples) and its start/finish events. Runs here use pace=realtime (2 s of wall clock) so
that frames are paced at the server's frame rate."""

import asyncio
import threading
import time

import numpy as np
import pytest

from shakelab import Unauthorized
from shakelab.telemetry import frame_time

from conftest import settle

SIGNALS = {"aref", "a", "err", "x", "dp", "ysp", "u"}


def start_run_soon(server, spec_id, delay_s=0.3):
    """Start a realtime run from another thread once the subscriber is connected."""
    box = {}

    def go():
        time.sleep(delay_s)
        box["run"] = server.client().start_run(spec_id, pace="realtime")

    th = threading.Thread(target=go)
    th.start()
    return th, box


def check_frames(frames, rate_hz):
    assert frames, "no frames"
    seqs = [f["seq"] for f in frames]
    assert seqs == sorted(seqs) and len(set(seqs)) == len(seqs)
    for f in frames:
        assert SIGNALS <= set(f["samples"])
        for v in f["samples"].values():
            assert isinstance(v, np.ndarray) and v.dtype == np.float64
        assert f["dt_s"] == pytest.approx(1.0 / rate_hz, rel=1e-6)
        assert np.all(np.isfinite(f["samples"]["a"]))
    # CONTRACT.md: err = aref - a, sample by sample
    f = max(frames, key=lambda f: np.max(np.abs(f["samples"]["a"] - f["samples"]["aref"])))
    assert np.max(np.abs(f["samples"]["a"] - f["samples"]["aref"])) > 0  # a frame where the sign shows
    np.testing.assert_allclose(f["samples"]["err"], f["samples"]["aref"] - f["samples"]["a"], atol=1e-9)
    t = frame_time(f)
    assert len(t) == len(f["samples"]["a"])


def test_sync_iterator_sees_a_run(server, approved_ident, short_spec):
    c = server.client()
    settle(c)
    rate = 500
    frames, events, first = [], [], None
    with c.telemetry(rate_hz=rate, timeout_s=30) as tm:
        th, box = start_run_soon(server, short_spec.id)
        for msg in tm:
            first = first or msg
            if msg["type"] == "frame" and msg.get("job"):
                frames.append(msg)
            elif msg["type"] == "event":
                events.append(msg)
                if msg["event"] == "job_finished":
                    break
        th.join()
    assert first["type"] == "hello"
    assert first["rate_hz"] == pytest.approx(rate)
    run_id = box["run"].id
    assert [e["event"] for e in events if (e.get("job") or {}).get("id") == run_id][:1] == ["job_started"]
    assert events[-1]["job"]["id"] == run_id
    assert all(f["job"] == {"type": "run", "id": run_id} or f["job"]["id"] == run_id for f in frames)
    # 2 s at 25 frames/s: expect dozens of frames, at least 10 even on a loaded machine
    assert len(frames) >= 10
    check_frames(frames, rate)
    samples = sum(len(f["samples"]["a"]) for f in frames)
    assert samples <= 2.6 * rate  # never more samples than the run (plus fades) holds
    assert frames[-1]["rms_error_m_s2"] >= 0
    c.wait(box["run"], 60)


def test_async_generator_sees_a_run(server, approved_ident, short_spec):
    c = server.client()
    settle(c)

    async def collect():
        frames = []
        agen = c.atelemetry(rate_hz=200)
        th, box = None, None
        async for msg in agen:
            if msg["type"] == "hello":
                th, box = start_run_soon(server, short_spec.id)
            elif msg["type"] == "frame" and msg.get("job"):
                frames.append(msg)
            elif msg["type"] == "event" and msg["event"] == "job_finished":
                break
        await agen.aclose()
        th.join()
        return frames, box["run"]

    frames, run = asyncio.run(asyncio.wait_for(collect(), 60))
    check_frames(frames, 200)
    assert c.wait(run, 60).status == "completed"


def test_telemetry_refuses_a_bad_token(server):
    from shakelab import Client

    with pytest.raises(Unauthorized):
        Client(server.url, token="bad", timeout_s=5).telemetry()
