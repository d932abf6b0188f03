"""A realtime run watched by 20 reading clients and one client that never reads (issue 6):
every reader gets every frame of the run at the frame rate, the frames concatenated equal the
archived signals decimated the same way, the stalled client changes neither the loop's overrun
count nor the others' frame timing, and loses frames it is told about."""

from __future__ import annotations

import asyncio
import time

import pytest

from ws_helpers import StalledClient, Watcher, concatenated

SIGNALS = ["aref", "a", "err", "x", "dp", "ysp", "u"]
RATE_HZ = 1000
DECIMATE = 10  # 10 kHz loop / 1000 Hz
FRAME_RATE_HZ = 25
SEED = 7
N_READERS = 20


async def _realtime_run(server, watchers, result, key, stalled_fill=False):
    stop = asyncio.Event()
    tasks = [asyncio.create_task(w.run(stop)) for w in watchers]
    await asyncio.wait_for(asyncio.gather(*(w.connected.wait() for w in watchers)), 30)
    if stalled_fill:
        # Fast runs first: their 2 x 50 frames arrive within a fraction of a second and fill the
        # stalled client's kernel buffers and queue, so it is dropping during the realtime run.
        for _ in range(2):
            await asyncio.to_thread(
                lambda: server.wait("runs", server.start_run(server.run_spec, SEED, "fast")))
    before = await asyncio.to_thread(server.get, "/api/v1/table")
    run_id = await asyncio.to_thread(server.start_run, server.run_spec, SEED, "realtime")
    result[key] = await asyncio.to_thread(server.wait, "runs", run_id)
    after = await asyncio.to_thread(server.get, "/api/v1/table")
    result[key + "_overruns"] = after["loop"]["overruns"] - before["loop"]["overruns"]
    result[key + "_ring_dropped"] = (after["loop"]["telemetry_dropped"]
                                     - before["loop"]["telemetry_dropped"])
    await asyncio.sleep(0.7)  # frames and events still in flight
    stop.set()
    await asyncio.gather(*tasks)


@pytest.fixture(scope="module")
def watched(server):
    """A control realtime run watched by 20 readers, then the same run watched by 20 readers
    and a stalled client; the tests below inspect what they left."""
    result = {}
    control = [Watcher(server.ws_base, server.token, RATE_HZ) for _ in range(N_READERS)]
    asyncio.run(_realtime_run(server, control, result, "control"))
    stalled = StalledClient(server.port, server.token, RATE_HZ)
    watchers = [Watcher(server.ws_base, server.token, RATE_HZ) for _ in range(N_READERS)]
    asyncio.run(_realtime_run(server, watchers, result, "run", stalled_fill=True))
    result["stalled_messages"] = stalled.drain(3.0)
    stalled.close()
    run = result["run"]
    result["signals"] = server.get(f"/api/v1/runs/{run['id']}/signals", names=",".join(SIGNALS),
                                   decimate=DECIMATE)
    result["watchers"] = watchers
    result["control_watchers"] = control
    print(f"overruns: control run {result['control_overruns']}, with the stalled client "
          f"{result['run_overruns']}")
    return result


def test_runs_completed(watched):
    assert watched["control"]["status"] == "completed", watched["control"]
    assert watched["run"]["status"] == "completed", watched["run"]
    # The pump kept up with the loop: no sample lost between the loop and the hub.
    assert watched["control_ring_dropped"] == 0
    assert watched["run_ring_dropped"] == 0


def test_every_reader_gets_frames_equal_to_archived_signals(watched):
    run_id = watched["run"]["id"]
    archived = watched["signals"]
    assert archived["dt_s"] == pytest.approx(1e-4 * DECIMATE)
    n = len(archived["signals"]["a"])
    assert n == round(watched["run"]["metrics"]["duration_s"] / (1e-4 * DECIMATE))
    for i, w in enumerate(watched["watchers"]):
        frames = w.job_frames("run", run_id)
        assert frames, f"reader {i} got no frame of run {run_id}"
        assert all(f["dt_s"] == pytest.approx(1e-4 * DECIMATE) for _, f in frames)
        # Frames tile the decimated stream of the job: first_index follows on.
        firsts = [f["first_index"] for _, f in frames]
        lengths = [len(f["samples"]["a"]) for _, f in frames]
        assert firsts[0] == 0, f"reader {i}: first frame starts at {firsts[0]}"
        assert all(firsts[k + 1] == firsts[k] + lengths[k] for k in range(len(frames) - 1)), i
        for name in SIGNALS:
            got = concatenated(frames, name)
            want = archived["signals"][name]
            assert len(got) == len(want), f"reader {i} {name}: {len(got)} samples, archive {len(want)}"
            bad = [k for k in range(len(want)) if got[k] != want[k]]
            assert not bad, (f"reader {i} {name}: {len(bad)} samples differ, first k={bad[0]}: "
                             f"frame {got[bad[0]]!r} archive {want[bad[0]]!r}")


def test_stalled_client_does_not_change_overruns(watched):
    # On a PREEMPT_RT host both counts are 0. On this shared 2-core machine the loop overruns
    # anyway (other processes take the cores), so the stalled client's run is compared with
    # the control run with the same readers: a loop that waited on the stalled client would
    # overrun on every cycle of the run (20000 in 2 s). The control run's count is itself a
    # sample of the machine's load, so the bound never goes below a tenth of the run's cycles.
    cycles = round(watched["run"]["metrics"]["duration_s"] / 1e-4)
    bound = max(2 * watched["control_overruns"] + 100, cycles // 10)
    assert watched["run_overruns"] <= bound, (
        watched["run_overruns"], watched["control_overruns"], cycles)


def _longest_gaps(watchers, run_id):
    out = []
    for w in watchers:
        times = [t for t, _ in w.job_frames("run", run_id)]
        out.append((len(times), max(b - a for a, b in zip(times, times[1:]))))
    return out


def test_readers_frames_keep_the_frame_rate(watched):
    run_id = watched["run"]["id"]
    duration_s = watched["run"]["metrics"]["duration_s"]
    # The control run's readers measure what the machine itself does to 20 asyncio readers in
    # one process (at load 10 on 2 cores a reader is descheduled for up to ~0.5 s); a frame held
    # up behind the stalled client would be a gap of many frame periods beyond that.
    control = _longest_gaps(watched["control_watchers"], watched["control"]["id"])
    # (0.61 s against a control of 0.15 s was seen at load 18: the floor is 20 frame periods.)
    bound = min(max(20 / FRAME_RATE_HZ, 2 * max(g for _, g in control) + 0.2), duration_s / 2)
    for i, (n, gap) in enumerate(_longest_gaps(watched["watchers"], run_id)):
        # One frame per 1/25 s of loop time; in realtime the loop time is wall time.
        assert n >= int(duration_s * FRAME_RATE_HZ) - 1, (i, n, duration_s)
        assert gap < bound, f"reader {i}: longest gap {gap:.3f} s (bound {bound:.3f} s)"


def test_stalled_client_lost_frames_and_is_told(watched):
    msgs = watched["stalled_messages"]
    frames = [m for m in msgs if m.get("type") == "frame"]
    assert frames, "the stalled client got nothing once it read"
    assert msgs[0]["type"] == "hello"
    dropped = [f["dropped"] for f in frames]
    assert dropped == sorted(dropped), "the drop count is cumulative"
    assert dropped[-1] > 0, "a client that never read lost no frame: its queue was never full"
    # Broadcast messages are never dropped: it still has the run's start and end events.
    run_id = watched["run"]["id"]
    events = [(m["job"]["id"], m["event"]) for m in msgs if m.get("type") == "event"]
    for job in (run_id - 2, run_id - 1):  # the two fast runs
        assert (job, "job_started") in events and (job, "job_finished") in events, events
    assert (run_id, "job_started") in events and (run_id, "job_finished") in events, events
    # The queue drops the oldest: what it still holds at the end is the realtime run's last frames.
    assert frames[-1]["job"]["id"] == run_id


def test_state_and_job_events_arrive(watched):
    run_id = watched["run"]["id"]
    for i, w in enumerate(watched["watchers"]):
        parsed = [m for _, m in w.parsed()]
        assert parsed[0]["type"] == "hello"
        assert parsed[0]["rate_hz"] == RATE_HZ
        # The upgrade queues the table's state for the new client: it follows hello at once.
        assert parsed[1]["type"] == "state" and parsed[1]["state"] == "idle", parsed[1]
        ev = [e for e in w.events() if (e.get("job") or {}).get("id") == run_id]
        names = [e["event"] for e in ev]
        assert names == ["job_started", "job_finished"], (i, names)
        assert ev[1]["t_s"] == pytest.approx(watched["run"]["metrics"]["duration_s"], abs=2e-4)
        assert ev[1]["detail"] == "completed"
        states = [s["state"] for s in w.states()]
        assert "running" in states and states[-1] == "idle", (i, states)
        # A viewer learns the job's end before the table turns idle: between the run's
        # job_finished and the end of the stream there is an idle state, and no idle state
        # comes between the run's job_started and its job_finished.
        kinds = [(m.get("type"), m.get("state") or m.get("event"), (m.get("job") or {}).get("id"))
                 for m in parsed if m.get("type") in ("state", "event")]
        started = kinds.index(("event", "job_started", run_id))
        finished = kinds.index(("event", "job_finished", run_id))
        assert ("state", "idle", None) not in kinds[started:finished], (i, kinds[started:finished + 1])
        assert any(k[:2] == ("state", "idle") for k in kinds[finished:]), (i, kinds[finished:])
