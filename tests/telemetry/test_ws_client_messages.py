"""What a telemetry client may send ({"rate_hz": R}) and what it gets back: the rate in effect, or
a problem naming what is wrong, with the stream going on; hostile messages never close the
server."""

from __future__ import annotations

import asyncio
import json

import requests
import websockets

from ws_helpers import contract


def exchange(server, messages: list, rate_hz: float = 100) -> list[dict]:
    """Sends each message (str or bytes) and collects the first rate/error answer to each."""

    async def go():
        answers = []
        async with websockets.connect(f"{server.ws_base}?rate_hz={rate_hz}",
                                      extra_headers=[("Authorization", f"Bearer {server.token}")],
                                      ping_interval=None) as ws:
            hello = contract.check_telemetry_message(await asyncio.wait_for(ws.recv(), 10))
            assert hello["type"] == "hello"
            for m in messages:
                await ws.send(m)
                while True:
                    a = contract.check_telemetry_message(await asyncio.wait_for(ws.recv(), 10))
                    if a["type"] in ("rate", "error"):
                        answers.append(a)
                        break
        return answers

    return asyncio.run(go())


def test_rate_change_is_answered_with_the_rate_in_effect(server):
    a = exchange(server, [json.dumps({"rate_hz": 500}), json.dumps({"rate_hz": 300})])
    assert a[0] == {"type": "rate", "rate_hz": 500.0}
    # 10 kHz / 300 Hz is no whole decimation: 33 samples, 303.03 Hz.
    assert a[1]["type"] == "rate" and abs(a[1]["rate_hz"] - 10000 / 33) < 1e-9


def test_invalid_messages_get_a_problem_naming_the_field(server):
    cases = [
        ("not json", 400, "/"),
        (json.dumps({"rate_hz": 5000}), 422, "/rate_hz"),
        (json.dumps({"rate_hz": -1}), 422, "/rate_hz"),
        (json.dumps({"rate_hz": "fast"}), 422, "/rate_hz"),
        (json.dumps({"rate": 5}), 422, "/rate"),
        ('{"rate_hz": 1e999}', 422, "/rate_hz"),
        ("[1,2,3]", 422, "/"),
        (b'{"rate_hz": 5, "\xff": 1}', 400, "/"),  # a binary frame with invalid UTF-8
    ]
    answers = exchange(server, [m for m, _, _ in cases])
    for (msg, status, field), a in zip(cases, answers):
        assert a["type"] == "error", (msg, a)
        p = a["problem"]
        assert p["status"] == status, (msg, p)
        fields = [e["field"] for e in p.get("errors", [])]
        assert field in fields or (field == "/" and status == 400), (msg, p)
    # The stream went on: a valid message after the invalid ones is still honoured.
    assert exchange(server, [json.dumps({"rate_hz": 200})])[0]["rate_hz"] == 200.0
    assert requests.get(server.url + "/api/v1/health", timeout=10).status_code == 200
