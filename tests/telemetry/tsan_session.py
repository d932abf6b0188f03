#!/usr/bin/python3
"""A short server session with telemetry clients attached, for the ThreadSanitizer build
(not a ctest test: the TSan binary is slow). Runs a small identification and a fast and a
realtime run with 3 clients watching, one of which leaves and one of which joins mid-run.

  TSAN_OPTIONS="halt_on_error=0 log_path=/tmp/tsan/shakelab" \\
    SHAKELAB_BIN=build-tsan/server/shakelab /usr/bin/python3 tests/telemetry/tsan_session.py
"""

from __future__ import annotations

import asyncio
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from conftest import RUN_SPEC, SMALL_IDENT, Server  # noqa: E402
from ws_helpers import Watcher  # noqa: E402


def main():
    s = Server(Path(tempfile.mkdtemp(prefix="shakelab-tsan-")))
    try:
        watchers = [Watcher(s.ws_base, s.token, r) for r in (1000, 500, 100)]

        async def go():
            stop = asyncio.Event()
            tasks = [asyncio.create_task(watchers[0].run(stop)),
                     asyncio.create_task(watchers[1].run(stop, leave_after_s=3.0))]
            await asyncio.gather(watchers[0].connected.wait(), watchers[1].connected.wait())
            ident = await asyncio.to_thread(s.post, "/api/v1/identifications", SMALL_IDENT)
            await asyncio.to_thread(s.wait, "identifications", ident["id"], 600)
            await asyncio.to_thread(s.post, f"/api/v1/identifications/{ident['id']}/approve")
            spec = (await asyncio.to_thread(s.post, "/api/v1/specs", RUN_SPEC))["id"]
            runs = []
            for pace in ("fast", "realtime"):
                rid = await asyncio.to_thread(s.start_run, spec, 7, pace)
                if pace == "realtime":
                    await asyncio.sleep(0.5)
                    tasks.append(asyncio.create_task(watchers[2].run(stop)))  # joins mid-run
                runs.append(await asyncio.to_thread(s.wait, "runs", rid, 600))
            await asyncio.sleep(1.0)
            stop.set()
            await asyncio.gather(*tasks)
            return runs

        runs = asyncio.run(go())
        for r in runs:
            print(f"run {r['id']}: {r['status']} rms {r['metrics']['accel_error_rms_m_s2']}")
        for i, w in enumerate(watchers):
            frames = sum(1 for _, m in w.parsed() if m.get("type") == "frame")
            print(f"client {i}: {len(w.messages)} messages, {frames} frames")
    finally:
        s.stop()
        print(f"server log: {s.log_path}")


if __name__ == "__main__":
    main()
