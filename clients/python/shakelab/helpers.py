"""Workflow helpers shared by the CLI and the example scripts."""

from __future__ import annotations

import copy
import json
import math
from typing import Any

from .client import Client
from .types import Spec


def subset_match(mine: Any, theirs: Any, rel_tol: float = 1e-9) -> bool:
    """True when every field of ``mine`` is present in ``theirs`` with an equal value (numbers to
    ``rel_tol``); extra fields in ``theirs`` (server defaults) are ignored."""
    if isinstance(mine, dict):
        return isinstance(theirs, dict) and all(
            k in theirs and subset_match(v, theirs[k], rel_tol) for k, v in mine.items())
    if isinstance(mine, (list, tuple)):
        return (isinstance(theirs, (list, tuple)) and len(mine) == len(theirs)
                and all(subset_match(a, b, rel_tol) for a, b in zip(mine, theirs)))
    if isinstance(mine, bool) or isinstance(theirs, bool):
        return mine == theirs
    if isinstance(mine, (int, float)) and isinstance(theirs, (int, float)):
        return math.isclose(mine, theirs, rel_tol=rel_tol, abs_tol=1e-15)
    return mine == theirs


def spec_body(spec: dict) -> dict:
    """The request body of a spec resource (its normalised ``spec`` field), or ``spec`` itself
    when it already is a body."""
    return copy.deepcopy(spec["spec"]) if "spec" in spec and isinstance(spec["spec"], dict) else copy.deepcopy(spec)


def find_spec(client: Client, body: dict) -> Spec | None:
    """An existing spec with the same name whose content matches ``body`` (see subset_match)."""
    for s in client.iter_specs():
        if s.get("name") != body.get("name"):
            continue
        full = client.get_spec(s.id)
        if subset_match(body, spec_body(full)):
            return full
    return None


def find_or_create_spec(client: Client, body: dict) -> tuple[Spec, bool]:
    """``(spec, created)``: reuse a matching spec (specs are immutable, so equal content is the
    same test) or create it."""
    found = find_spec(client, body)
    if found is not None:
        return found, False
    return client.create_spec(body), True


def level_name(base_name: str, level_db: float) -> str:
    return f"{base_name} @{level_db:+g} dB"


def spec_at_level(client: Client, base: dict, level_db: float) -> tuple[Spec, bool]:
    """The spec equal to ``base`` (a body or a spec resource) but at ``level_db``, named
    ``"<name> @<level> dB"``; reused if it exists. Specs are immutable, so a level is a spec."""
    body = spec_body(base)
    if float(body.get("level_db", 0.0)) == float(level_db):
        return find_or_create_spec(client, body)
    root = body["name"].split(" @", 1)[0]
    body["name"] = level_name(root, level_db)
    body["level_db"] = level_db
    return find_or_create_spec(client, body)


def run_verdict(run: dict) -> tuple[str, str]:
    """("PASS" | "FAIL" | "INCOMPLETE" | "", why): the verdict the server states for a run
    (metrics.acceptance, issue 12). A run that did not complete is INCOMPLETE and never passes;
    "" while it is queued or running, or when its spec states no criterion."""
    status = run.get("status")
    if status in (None, "queued", "running"):
        return "", ""
    m = run.get("metrics") or {}
    reasons = "; ".join((m.get("acceptance") or {}).get("reasons") or [])
    if status != "completed":
        detail = run.get("abort_detail") or run.get("error") or ""
        return "INCOMPLETE", reasons or (f"{status}: {detail}" if detail else status)
    passed = m.get("acceptance_passed")
    if passed is None:
        return "", ""
    return ("PASS", "") if passed else ("FAIL", reasons)


def run_conditions(run: dict) -> dict:
    """What decides a run's outcome besides the server's code: the spec (immutable, so its id
    fixes reference, level, controller, gains and acceptance), the identification it used, the
    simulated plant's noise and seed, and the pacing. Two runs with equal conditions are the
    same test (issue 12: a campaign reuses only an exact match)."""
    req = run.get("request") or {}
    sim = req.get("simulation") or {}
    return {"spec_id": run.get("spec_id"), "level_db": float(run.get("level_db", 0.0)),
            "identification_id": run.get("identification_id"),
            "noise": bool(sim.get("noise", False)), "seed": sim.get("seed"),
            "pace": req.get("pace")}


def conditions_text(run: dict, spec: dict | None) -> str:
    """One line a report prints: spec, level, identification, noise/seed, controller and gains."""
    c = run_conditions(run)
    body = spec_body(spec) if spec else {}
    ctl = body.get("controller") or {}
    gains = ctl.get("tvc_gains") or {}
    gains_txt = ", ".join(f"{k} {v:g}" for k, v in gains.items() if isinstance(v, (int, float)))
    sim = "noise on" if c["noise"] else "noise off"
    if c["seed"] is not None:
        sim += f", seed {c['seed']}"
    return (f"spec {c['spec_id']} '{body.get('name', '')}' at {c['level_db']:+g} dB · "
            f"identification {c['identification_id']} · {sim} · controller {ctl.get('kind', '?')}"
            + (f" ({gains_txt})" if gains_txt else "")
            + (f" · pace {c['pace']}" if c["pace"] else ""))


def acceptance_threshold(spec: dict) -> float | None:
    acc = spec_body(spec).get("acceptance") or {}
    v = acc.get("accel_error_rms_m_s2")
    return None if v is None else float(v)


def wait_table_idle(client: Client, timeout_s: float = 600, poll_s: float = 0.25) -> dict:
    """Block until the table has no current job (a fault raises ShakeLabError: it needs a person)."""
    import time

    from .errors import ShakeLabError, WaitTimeout

    deadline = time.monotonic() + timeout_s
    while True:
        t = client.table()
        if t.get("state") == "fault":
            f = t.get("fault") or {}
            raise ShakeLabError(f"table in fault ({f.get('reason')}: {f.get('detail')}); "
                                "an operator must clear it (shakelabctl reset)")
        if not t.get("current_job"):
            return t
        if time.monotonic() > deadline:
            raise WaitTimeout(f"table still busy with {t['current_job']} after {timeout_s} s", t)
        time.sleep(poll_s)


def ensure_identification(client: Client, request: dict | None = None, *, new: bool = False,
                          timeout_s: float = 3600, progress=None, log=print):
    """The approved identification, or a new one run with ``request`` and approved (engineer
    token needed). Returns ``(identification, created)``."""
    from .errors import Forbidden, ShakeLabError

    approved = client.table().get("approved_identification_id")
    if approved is not None and not new:
        ident = client.get_identification(approved)
        log(f"using approved identification {ident.id}")
        return ident, False
    wait_table_idle(client, timeout_s)
    ident = client.start_identification(request or {})
    log(f"identification {ident.id} started: {json.dumps(request or {'defaults': 'server config'})}")
    ident = client.wait(ident, timeout_s, progress=progress)
    if ident.status != "completed":
        raise ShakeLabError(f"identification {ident.id} ended {ident.status}: {ident.get('error')}")
    try:
        ident = client.approve_identification(ident.id)
    except Forbidden as e:
        raise ShakeLabError(f"identification {ident.id} completed but approving it needs an engineer "
                            f"token ({e.detail}); approve it with `shakelabctl approve {ident.id}` "
                            "and rerun") from e
    q = ident.get("quality") or {}
    log(f"identification {ident.id} approved; min coherence in band {q.get('min_coherence_in_band')}, "
        f"estimator {q.get('estimator')} ({q.get('estimator_reason')})")
    return ident, True
