"""Events of a run that trips the rms interlock, and clients that come and go mid-run without
effect on the run's result."""

from __future__ import annotations

import asyncio
import random

import pytest

from ws_helpers import Watcher

SEED = 7


def test_interlock_trip_event_and_fault_state(server):
    server.wait_idle()
    w = Watcher(server.ws_base, server.token, 100)

    async def scenario():
        stop = asyncio.Event()
        task = asyncio.create_task(w.run(stop))
        await asyncio.wait_for(w.connected.wait(), 30)
        run_id = await asyncio.to_thread(server.start_run, server.trip_spec, SEED)
        run = await asyncio.to_thread(server.wait, "runs", run_id)
        await asyncio.sleep(0.5)
        stop.set()
        await task
        return run

    try:
        run = asyncio.run(scenario())
    finally:
        if server.get("/api/v1/table")["state"] == "fault":
            server.post("/api/v1/table/reset")
    assert run["status"] == "aborted", run
    assert run["abort_reason"] == "rms_error", run
    ev = [e for e in w.events() if (e.get("job") or {}).get("id") == run["id"]]
    names = [e["event"] for e in ev]
    assert names == ["job_started", "interlock_trip", "job_finished"], names
    trip = ev[1]
    assert trip["reason"] == "rms_error"
    assert trip["detail"]
    # Trip and end times are the job's own time (0 at its first sample), as abort_time_s.
    assert trip["t_s"] == run["abort_time_s"]
    assert 0.0 <= trip["t_s"] < ev[2]["t_s"], ev
    assert ev[2]["detail"] == "aborted"
    states = [s["state"] for s in w.states()]
    assert "fault" in states, states
    assert server.get("/api/v1/table")["state"] == "idle"  # after the reset above


def test_job_started_time_is_the_jobs_own_time(server):
    server.wait_idle()
    w = Watcher(server.ws_base, server.token, 50)

    async def scenario():
        stop = asyncio.Event()
        task = asyncio.create_task(w.run(stop))
        await asyncio.wait_for(w.connected.wait(), 30)
        run_id = await asyncio.to_thread(server.start_run, server.run_spec, SEED, "fast")
        run = await asyncio.to_thread(server.wait, "runs", run_id)
        await asyncio.sleep(0.3)
        stop.set()
        await task
        return run

    run = asyncio.run(scenario())
    started = [e for e in w.events() if e["event"] == "job_started"
               and (e.get("job") or {}).get("id") == run["id"]]
    assert len(started) == 1
    assert started[0]["t_s"] == 0.0


def test_clients_joining_and_leaving_mid_run_do_not_change_the_result(server):
    unwatched = server.wait("runs", server.start_run(server.run_spec, SEED, "fast"))
    rng = random.Random(11)

    async def churn():
        stop = asyncio.Event()
        tasks = []
        run_id = await asyncio.to_thread(server.start_run, server.run_spec, SEED, "realtime")
        done = asyncio.create_task(asyncio.to_thread(server.wait, "runs", run_id))
        while not done.done():
            w = Watcher(server.ws_base, server.token, rng.choice([1000, 500, 50]))
            tasks.append(asyncio.create_task(w.run(stop, leave_after_s=rng.uniform(0.05, 0.6))))
            await asyncio.sleep(rng.uniform(0.02, 0.15))
        stop.set()
        await asyncio.gather(*tasks)
        return done.result(), len(tasks)

    watched, n_clients = asyncio.run(churn())
    assert n_clients >= 10
    assert watched["status"] == unwatched["status"] == "completed"
    for key in ("accel_error_rms_m_s2", "accel_error_peak_m_s2", "peak_displacement_m",
                "peak_velocity_m_s", "peak_accel_m_s2", "duration_s"):
        assert watched["metrics"][key] == unwatched["metrics"][key], key
