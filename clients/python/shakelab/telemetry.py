"""Live telemetry over the ``/api/v1/telemetry`` WebSocket (python3-websockets, asyncio API).

Messages are the server's JSON objects (``hello``, ``frame``, ``state``, ``event``); in a
``frame`` the ``samples`` lists are turned into float64 numpy arrays.
"""

from __future__ import annotations

import asyncio
import json
from typing import AsyncIterator

import numpy as np
import websockets

from .errors import TransportError, Unauthorized, Forbidden, problem_error

_MAX_MESSAGE_BYTES = 16 * 1024 * 1024


def decode(text: str | bytes) -> dict:
    """One telemetry message as a dict, frame samples as numpy arrays."""
    msg = json.loads(text)
    if isinstance(msg, dict) and msg.get("type") == "frame" and isinstance(msg.get("samples"), dict):
        msg["samples"] = {k: np.asarray(v, dtype=np.float64) for k, v in msg["samples"].items()}
    return msg


def frame_time(msg: dict) -> np.ndarray:
    """Time stamps (s) of a frame's samples: ``t0_s + k*dt_s``."""
    n = max((len(v) for v in msg.get("samples", {}).values()), default=0)
    return float(msg.get("t0_s", 0.0)) + np.arange(n) * float(msg.get("dt_s", 0.0))


async def _connect(url: str, token: str | None, connect_timeout_s: float, keepalive: bool):
    headers = [("Authorization", f"Bearer {token}")] if token else []
    try:
        return await websockets.connect(
            url, extra_headers=headers, open_timeout=connect_timeout_s, max_size=_MAX_MESSAGE_BYTES,
            ping_interval=20 if keepalive else None, close_timeout=2)
    except websockets.exceptions.InvalidStatusCode as e:
        cls = {401: Unauthorized, 403: Forbidden}.get(e.status_code)
        problem = {"title": "WebSocket handshake refused", "detail": f"{url}: HTTP {e.status_code}"}
        raise (cls(e.status_code, problem) if cls else problem_error(e.status_code, problem)) from e
    except (OSError, asyncio.TimeoutError, websockets.exceptions.WebSocketException) as e:
        raise TransportError(f"telemetry {url}: {e!r}") from e


async def atelemetry(url: str, token: str | None = None, *, connect_timeout_s: float = 10,
                     ) -> AsyncIterator[dict]:
    """Async generator of telemetry messages until the server closes the connection.

    ``await agen.asend({"rate_hz": 200})`` is not supported; open a new stream with another
    ``rate_hz`` instead (the URL carries it)."""
    ws = await _connect(url, token, connect_timeout_s, keepalive=True)
    try:
        async for text in ws:
            yield decode(text)
    except websockets.exceptions.ConnectionClosedError as e:
        raise TransportError(f"telemetry {url}: connection lost: {e}") from e
    finally:
        await ws.close()


class Telemetry:
    """Synchronous iterator over telemetry messages.

    Runs a private asyncio loop only while a message is awaited, so a consumer that stops
    reading simply stops receiving (the server drops frames for it and says so in ``dropped``).
    ``timeout_s`` bounds the wait for each message (``TimeoutError``); ``None`` waits forever.
    Iteration ends when the server closes the connection.
    """

    def __init__(self, url: str, token: str | None = None, *, timeout_s: float | None = None,
                 connect_timeout_s: float = 10):
        self.url = url
        self.timeout_s = timeout_s
        self._loop = asyncio.new_event_loop()
        self._ws = self._loop.run_until_complete(_connect(url, token, connect_timeout_s, keepalive=False))

    def __iter__(self):
        return self

    def __next__(self) -> dict:
        if self._ws is None:
            raise StopIteration
        try:
            text = self._loop.run_until_complete(asyncio.wait_for(self._ws.recv(), self.timeout_s))
        except websockets.exceptions.ConnectionClosedOK:
            self.close()
            raise StopIteration
        except websockets.exceptions.ConnectionClosedError as e:
            self.close()
            raise TransportError(f"telemetry {self.url}: connection lost: {e}") from e
        except asyncio.TimeoutError as e:
            raise TimeoutError(f"telemetry {self.url}: no message within {self.timeout_s} s") from e
        return decode(text)

    def send(self, message: dict) -> None:
        """Send a control message, e.g. ``{"rate_hz": 500}``."""
        self._loop.run_until_complete(self._ws.send(json.dumps(message)))

    def close(self) -> None:
        if self._ws is not None:
            try:
                self._loop.run_until_complete(self._ws.close())
            except Exception:  # closing a dead socket: nothing left to do
                pass
            self._ws = None
        if not self._loop.is_closed():
            self._loop.close()

    def __enter__(self) -> "Telemetry":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass
