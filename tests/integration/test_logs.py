"""Logs a lab can read: one line per job start and end, and JSON lines for log collectors."""

import json

from conftest import SMALL_IDENT, random_spec


def test_json_log_lines_name_each_job_start_and_end(make_server):
    s = make_server(config={"server": {"log_format": "json"}}, log_level="info")
    s.identify()
    spec = s.create_spec(random_spec(name="logged \"quoted\" \\ name"))
    run = s.run(spec["id"])
    assert run["status"] == "completed", run
    s.stop()
    lines = [line for line in (s.data_dir / "server.log").read_text().splitlines() if line]
    records = [json.loads(line) for line in lines]  # every line is one JSON object
    assert all(set(r) == {"time", "level", "msg"} for r in records), records[:3]
    assert all(r["time"].endswith("Z") for r in records)
    msgs = [r["msg"] for r in records]
    assert "job start: identification 1" in msgs, msgs
    assert "job start: run 1" in msgs, msgs
    ends = [m for m in msgs if m.startswith("job end: ")]
    assert any(m.startswith("job end: identification 1 completed after ") for m in ends), ends
    assert any(m.startswith("job end: run 1 completed after ") and m.endswith(" s wall")
               for m in ends), ends


def test_text_log_names_a_trip_with_value_and_limit(make_server):
    # An abort threshold no real run meets: the RMS-error interlock trips the run.
    s = make_server(log_level="info")
    s.identify(dict(SMALL_IDENT))
    spec = s.create_spec(random_spec(name="trips", abort=1e-6, acceptance=1e-6))
    run = s.run(spec["id"])
    assert run["status"] != "completed", run
    s.stop()
    text = (s.data_dir / "server.log").read_text()
    end = [line for line in text.splitlines() if "job end: run 1 " in line]
    assert end, text[-2000:]
    assert "interlock" in end[0] and "value" in end[0] and "limit" in end[0], end[0]
