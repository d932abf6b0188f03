"""The server on a hardware plant: `shakelab serve --plant udp://...` against `shakelab io-unit`.

- lockstep (--pace fast): a run equals the same run on the simulator (commands bit for bit,
  readings within one rounding); /health and /table name the plant; a `simulation` block is 409;
- realtime: a 20 s run completes and /table reports the link's round trip and lost/late frames;
- the unit killed mid-run: the run ends `aborted` with reason `io`, the table in fault until reset;
- the server killed with SIGKILL mid-run: the unit ramps its valve to 0 V within watchdog_ms plus
  the ramp and holds the table at rest without touching the end stops;
- a unit of another protocol version: the server refuses it at start, before any motion.

Realtime tests assert completion and bounded counts and print the latency figures; the machine
running them may be shared and loaded.
"""

import csv
import io
import json
import math
import queue
import socket
import struct
import subprocess
import threading
import time
import zlib

import pytest

from conftest import binary

DT = 1e-4


class IoUnit:
    """One `shakelab io-unit` on a free loopback port; its JSON event lines are collected."""

    def __init__(self, *args):
        self.proc = subprocess.Popen([str(binary()), "io-unit", "--listen", "127.0.0.1:0", *args],
                                     stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        self.events = queue.Queue()
        self.seen = []
        threading.Thread(target=self._read, daemon=True).start()
        hello = self.next_event(10)
        assert hello and hello["event"] == "listening", hello
        self.address = hello["listen"]

    def _read(self):
        for line in self.proc.stdout:
            self.events.put(json.loads(line))

    def next_event(self, timeout_s):
        try:
            e = self.events.get(timeout=timeout_s)
        except queue.Empty:
            return None
        self.seen.append(e)
        return e

    def wait_for(self, name, timeout_s):
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            e = self.next_event(max(0.01, end - time.monotonic()))
            if e and e["event"] == name:
                return e
        return None

    def kill(self):
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()

    def stop(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            self.proc.wait(timeout=10)


@pytest.fixture
def make_unit():
    units = []

    def make(*args):
        u = IoUnit(*args)
        units.append(u)
        return u

    yield make
    for u in units:
        u.kill()


def open_loop_spec(duration_s, amplitude_v=0.3, freq_hz=2.0, name="open-loop"):
    n = int(round(duration_s / DT)) + 1
    # A sine on the valve with a half-second cosine fade in and out: the table swings a few mm.
    fade = int(0.5 / DT)
    samples = []
    for i in range(n):
        w = 1.0
        if i < fade:
            w = 0.5 * (1 - math.cos(math.pi * i / fade))
        elif i > n - 1 - fade:
            w = 0.5 * (1 - math.cos(math.pi * (n - 1 - i) / fade))
        samples.append(round(amplitude_v * w * math.sin(2 * math.pi * freq_hz * i * DT), 12))
    return {"name": name, "reference": None,
            "controller": {"kind": "open_loop", "drive": {"dt_s": DT, "samples_v": samples}}}


def signals(server, run_id, names="u,a,x,ysp"):
    r = server.get(f"/api/v1/runs/{run_id}/signals?names={names}&format=csv")
    assert r.status_code == 200, r.text
    rows = list(csv.reader(io.StringIO(r.text)))
    header, data = rows[0], rows[1:]
    return {h: [float(row[i]) for row in data] for i, h in enumerate(header)}


def start_run(server, spec_id, **extra):
    r = server.post("/api/v1/runs", {"spec_id": spec_id, **extra}, role="operator")
    assert r.status_code == 202, r.text
    return r.json()["id"]


def wait_moving(server, plant_s, run_id=None, timeout_s=30.0):
    """Waits until the run on the table has been on the loop for plant_s of plant time. The
    table is "running" from admission on, before the job's session with the unit is open.
    With run_id, a run that ended before (a machine stall tripping io) skips the test."""
    deadline = time.monotonic() + timeout_s
    while True:
        job = server.get("/api/v1/table").json().get("current_job")
        if job and job.get("elapsed_s", 0.0) >= plant_s:
            return
        if run_id is not None and not job:
            run = server.get(f"/api/v1/runs/{run_id}").json()
            if run["status"] not in ("queued", "running"):
                skip_if_stalled(server, run)
                raise AssertionError(f"the run ended before {plant_s} s of plant time: {run}")
        assert time.monotonic() < deadline, f"the run did not reach {plant_s} s of plant time"
        time.sleep(0.02)


def skip_if_stalled(server, run, max_missed=50):
    """Nobody injects faults in the tests that call this: a link silent for max_missed cycles
    on loopback (5 ms; seen in a clean clone's suite with other tests on both cores), or a unit whose watchdog saw no command in time, is the machine descheduling
    the loop or the unit (seen at load 10-20 on 2 cores, the real-time threads throttled). The
    io stop was the right answer; the skip message says how long the stall was. On an
    unloaded machine (CI) the run goes on."""
    link = server.get("/api/v1/table").json()["loop"]["io"]
    stalled = (link["longest_missed_burst"] >= max_missed
               or "stopped following commands" in (run.get("abort_detail") or ""))
    if run["status"] == "aborted" and run["abort_reason"] == "io" and stalled:
        pytest.skip(f"the machine stalled the link {link['longest_missed_burst'] / 10:.1f} ms: "
                    f"the run rightly stopped for io ({run['abort_detail']})")


def udp_config(max_missed=50, watchdog_ms=None):
    # The lab default is 5 missed cycles; a shared test machine stalls longer than 0.5 ms at
    # times, so the realtime tests allow 5 ms and inject faults far beyond it.
    c = {"plant": {"udp": {"max_missed": max_missed, "reply_timeout_us": 80}}}
    if watchdog_ms:
        c["io_unit"] = {"watchdog_ms": watchdog_ms}
    return c


def test_lockstep_run_equals_the_simulator(make_server, make_unit, tmp_path):
    unit = make_unit()
    hw = make_server(subdir="udp", extra_args=["--plant", f"udp://{unit.address}"])
    sim = make_server(subdir="sim")
    assert hw.get("/api/v1/health", role=None).json()["plant"] == "udp"
    assert sim.get("/api/v1/health", role=None).json()["plant"] == "simulated"
    spec = open_loop_spec(2.0)
    runs = {}
    for name, s in (("udp", hw), ("sim", sim)):
        spec_id = s.create_spec(spec)["id"]
        run_id = start_run(s, spec_id)
        run = s.wait_status(f"/api/v1/runs/{run_id}", {"completed", "aborted", "failed"})
        assert run["status"] == "completed", run
        runs[name] = signals(s, run_id)
    a, b = runs["sim"], runs["udp"]
    assert a["t_s"] == b["t_s"]
    assert a["u"] == b["u"]  # the commands: bit for bit (CSV carries 17 digits)
    for name in ("a", "x", "ysp"):
        peak = max(abs(v) for v in a[name])
        worst = max(abs(p - q) for p, q in zip(a[name], b[name]))
        assert worst <= 4.5e-16 * peak, (name, worst, peak)
    table = hw.get("/api/v1/table").json()
    assert table["plant"] == "udp"
    link = table["loop"]["io"]
    assert link["mode"] == "lockstep" and link["missed"] == 0 and link["fresh"] == link["cycles"]
    # Noise and seed belong to the unit: a simulation block is a conflict on hardware.
    spec_id = hw.get("/api/v1/specs").json()["items"][0]["id"]
    r = hw.post("/api/v1/runs", {"spec_id": spec_id, "simulation": {"noise": True, "seed": 2}},
                role="operator")
    assert r.status_code == 409, r.text
    assert "simulation" in r.json()["detail"]
    metrics = hw.get("/metrics").text
    assert "shakelab_io_cycles_total" in metrics and "shakelab_io_round_trip_seconds" in metrics


def test_realtime_20_s_run_reports_round_trip_and_losses(make_server, make_unit):
    unit = make_unit()
    hw = make_server(subdir="rt", pace="realtime", config=udp_config(),
                     extra_args=["--plant", f"udp://{unit.address}"])
    spec_id = hw.create_spec(open_loop_spec(20.0))["id"]
    run_id = start_run(hw, spec_id)
    run = hw.wait_status(f"/api/v1/runs/{run_id}", {"completed", "aborted", "failed"},
                         timeout_s=90)
    link = hw.get("/api/v1/table").json()["loop"]["io"]
    print(f"\n[realtime 20 s] {run['status']}: cycles {link['cycles']} fresh {link['fresh']} "
          f"missed {link['missed']} late {link['late']} lost {link['lost']} corrupt "
          f"{link['corrupt']} longest missed burst {link['longest_missed_burst']}; round trip "
          f"p50 {link['rtt_us']['p50']:.1f} p99 {link['rtt_us']['p99']:.1f} "
          f"p99.9 {link['rtt_us']['p999']:.1f} max {link['rtt_us']['max']:.1f} us")
    skip_if_stalled(hw, run)
    assert run["status"] == "completed", run
    assert run["metrics"]["duration_s"] == pytest.approx(20.0, abs=1e-3)
    assert link["mode"] == "realtime"
    assert abs(link["fresh"] + link["missed"] - link["cycles"]) <= 2  # read while it runs
    assert link["cycles"] >= 200000
    assert link["missed"] < 0.2 * link["cycles"]  # a bounded count, whatever the machine does
    assert link["rtt_us"]["count"] >= link["fresh"]
    assert link["rtt_us"]["p50"] > 0


def test_killed_unit_aborts_the_run_with_io_and_faults_the_table(make_server, make_unit):
    unit = make_unit()
    hw = make_server(subdir="kill", pace="realtime", config=udp_config(),
                     extra_args=["--plant", f"udp://{unit.address}"])
    spec_id = hw.create_spec(open_loop_spec(5.0))["id"]
    run_id = start_run(hw, spec_id)
    wait_moving(hw, 1.0, run_id)
    unit.kill()
    run = hw.wait_status(f"/api/v1/runs/{run_id}", {"completed", "aborted", "failed"})
    assert run["status"] == "aborted", (run.get("error"), run)
    assert run["abort_reason"] == "io", run
    assert "without a fresh reading" in run["abort_detail"]
    assert run["abort_time_s"] < 4.0
    table = hw.get("/api/v1/table").json()
    assert table["state"] == "fault" and table["fault"]["reason"] == "io", table
    # The planned stop for a lost link: the last command ramped to exactly 0 V, and every reading
    # that came back was inside the stroke.
    sig = signals(hw, run_id, "u,x")
    assert sig["u"][-1] == 0.0
    assert max(abs(x) for x in sig["x"] if math.isfinite(x)) < 0.14
    time.sleep(0.3)
    assert hw.get("/api/v1/table").json()["state"] == "fault"  # until reset
    r = hw.post("/api/v1/table/reset", role="operator")
    assert r.status_code == 200, r.text
    # The unit is gone: the next run cannot open its session and fails before any motion.
    run2 = hw.wait_status(f"/api/v1/runs/{start_run(hw, spec_id)}",
                          {"completed", "aborted", "failed"})
    assert run2["status"] == "failed", run2


def test_sigkill_of_the_server_leaves_the_unit_to_ramp_and_hold(make_server, make_unit, tmp_path):
    # watchdog_ms 20 rather than the default 5: on a loaded test machine the server's loop can
    # stall 5 ms while idle, and the unit rightly trips on it; the default's exact timing is
    # tested with a fake clock (test_io_unit) and through the process (test_io_unit_process).
    cfg = tmp_path / "unit.json"
    cfg.write_text(json.dumps({"io_unit": {"watchdog_ms": 20}}))
    unit = make_unit("--config", str(cfg))
    hw = make_server(subdir="crash", pace="realtime", config=udp_config(),
                     extra_args=["--plant", f"udp://{unit.address}"])
    spec_id = hw.create_spec(open_loop_spec(8.0, amplitude_v=0.6))["id"]
    wait_moving(hw, 1.5, start_run(hw, spec_id))  # the table swinging at up to 0.14 m/s
    killed = time.monotonic()
    hw.crash()
    trip = unit.wait_for("watchdog_tripped", 5)
    while trip and trip["monotonic_s"] < killed - 0.05:  # an earlier stall's, before the run
        trip = unit.wait_for("watchdog_tripped", 5)
    zero = unit.wait_for("valve_at_zero", 5)
    rest = unit.wait_for("table_at_rest", 10)
    assert trip and zero and rest, unit.seen
    print(f"\n[watchdog] tripped {trip['since_last_command_ms']:.2f} ms after the last command, "
          f"valve {trip['valve_v']:.3f} V, table at {trip['v_m_s']:.3f} m/s; valve at 0 V "
          f"{zero['since_last_command_ms']:.2f} ms after the last command; at rest at "
          f"x = {rest['x_m']:.4f} m, max |x| {rest['max_abs_x_m']:.4f} m (end-stop buffer at "
          f"{rest['end_stop_contact_m']:.4f} m)")
    assert trip["since_last_command_ms"] >= 20.0
    # It was swinging: a 2 Hz sine has |v| small only where |x| is near its extreme, so judge
    # the swing by both (the kill lands at any phase; |v| alone is < 0.01 m/s 5 % of the time).
    omega = 2 * math.pi * 2.0
    assert max(abs(trip["v_m_s"]), omega * abs(trip["x_m"])) > 0.01, trip
    # watchdog + ramp = 120 ms; 20 ms more for the unit's own scheduling on a loaded machine
    assert zero["since_last_command_ms"] <= 20.0 + 100.0 + 20.0
    assert zero["valve_v"] == 0.0
    assert rest["max_abs_x_m"] < rest["end_stop_contact_m"]
    assert abs(rest["v_m_s"]) < 1e-3


def fake_unit_of_version(version):
    """A socket that answers every datagram with a HELLO_ACK of another protocol version."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.settimeout(0.1)
    got = {"commands": 0, "hellos": 0, "stop": False}

    def serve():
        while not got["stop"]:
            try:
                data, peer = sock.recvfrom(2048)
            except socket.timeout:
                continue
            kind = struct.unpack_from("<H", data, 6)[0]
            got["hellos" if kind == 1 else "commands"] += 1
            # version N header (magic, version, type 2, unit, session, seq) + 32 bytes of ack
            # fields + an empty sample block, sealed with the CRC-32 every version keeps last.
            body = struct.pack("<IHHIIQ", 0x4F494B53, version, 2, 9, 0, 0) + bytes(32 + 24)
            sock.sendto(body + struct.pack("<I", zlib.crc32(body)), peer)

    t = threading.Thread(target=serve, daemon=True)
    t.start()
    return sock, got, t


def test_a_unit_of_another_version_is_refused_before_motion(tmp_path):
    sock, got, thread = fake_unit_of_version(2)
    try:
        addr = "127.0.0.1:%d" % sock.getsockname()[1]
        out = subprocess.run([str(binary()), "serve", "--port", "0", "--data-dir",
                              str(tmp_path / "v2"), "--plant", f"udp://{addr}"],
                             capture_output=True, text=True, timeout=30)
        assert out.returncode != 0
        assert "speaks protocol version 2" in out.stderr, out.stderr
        assert "refused before motion" in out.stderr
        assert got["hellos"] >= 1 and got["commands"] == 0
    finally:
        got["stop"] = True
        thread.join()
        sock.close()
