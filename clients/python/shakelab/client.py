"""Synchronous HTTP client of the ShakeLab API v1 (api/CONTRACT.md), one method per operation."""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any, Callable, Iterable
from urllib.parse import urlsplit, urlunsplit, urlencode

import requests

from .errors import ShakeLabError, TransportError, WaitTimeout, problem_error
from .types import Frf, Identification, Resource, Run, Signals, Spec

DEFAULT_URL = "http://127.0.0.1:8080"
DEFAULT_SIGNALS = ("aref", "a", "err", "x", "dp", "ysp", "u")
# An identification's spectral estimators and excitations (api/openapi.json, IdentificationRequest);
# "auto", the server's default, picks Hv or H1 from the noise floor measured at rest.
ESTIMATORS = ("auto", "h1", "h2", "hv")
EXCITATIONS = ("flat", "shaped")


def resolve_token(token: str | None = None, data_dir: str | os.PathLike | None = None) -> str | None:
    """The bearer token to use: ``token`` if given, else env ``SHAKELAB_TOKEN``, else the first
    line of the file named by env ``SHAKELAB_TOKEN_FILE``, else ``DATA_DIR/engineer.token`` with
    DATA_DIR from ``data_dir``, env ``SHAKELAB_DATA_DIR`` or ``./data`` (the server's default).
    ``None`` when nothing is found (only health and openapi work then)."""
    if token:
        return token.strip()
    env = os.environ.get("SHAKELAB_TOKEN")
    if env:
        return env.strip()
    candidates = []
    if os.environ.get("SHAKELAB_TOKEN_FILE"):
        candidates.append(Path(os.environ["SHAKELAB_TOKEN_FILE"]))
    candidates.append(Path(data_dir or os.environ.get("SHAKELAB_DATA_DIR") or "data") / "engineer.token")
    for p in candidates:
        try:
            text = p.read_text().strip()
        except OSError:
            continue
        if text:
            return text.splitlines()[0].strip()
    return None


class Client:
    """ShakeLab REST client.

    ``base_url`` like ``http://127.0.0.1:8080`` (default env ``SHAKELAB_URL``); ``token`` see
    :func:`resolve_token`; ``timeout_s`` applies to every request (connect and read).
    Methods return decoded JSON (dict subclasses :class:`Spec`, :class:`Identification`,
    :class:`Run`), numpy-backed :class:`Signals` and :class:`Frf`, and raise
    :class:`~shakelab.errors.ProblemError` subclasses on HTTP errors.
    """

    def __init__(self, base_url: str | None = None, token: str | None = None, timeout_s: float = 10,
                 *, data_dir: str | os.PathLike | None = None):
        self.base_url = (base_url or os.environ.get("SHAKELAB_URL") or DEFAULT_URL).rstrip("/")
        self.token = resolve_token(token, data_dir)
        self.timeout_s = float(timeout_s)
        self._http = requests.Session()
        self._http.headers["Accept"] = "application/json, application/problem+json"
        self._http.headers["User-Agent"] = "shakelab-python/0.1"
        if self.token:
            self._http.headers["Authorization"] = f"Bearer {self.token}"

    # ------------------------------------------------------------------ plumbing
    def close(self) -> None:
        self._http.close()

    def __enter__(self) -> "Client":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def url(self, path: str) -> str:
        return self.base_url + path

    def request(self, method: str, path: str, *, json_body: Any = None, params: dict | None = None,
                timeout_s: float | None = None, raw: bool = False):
        """One HTTP exchange. Returns decoded JSON (None for 204), or the ``requests.Response``
        when ``raw``. Raises ProblemError subclasses for status >= 400, TransportError when the
        server cannot be reached in time."""
        url = self.url(path)
        params = {k: v for k, v in (params or {}).items() if v is not None}
        try:
            resp = self._http.request(method, url, json=json_body, params=params or None,
                                      timeout=timeout_s or self.timeout_s)
        except requests.Timeout as e:
            raise TransportError(f"{method} {url}: no answer within {timeout_s or self.timeout_s} s") from e
        except requests.RequestException as e:
            raise TransportError(f"{method} {url}: {e}") from e
        if resp.status_code >= 400:
            raise problem_error(resp.status_code, _problem_of(resp), method=method, url=url)
        if raw:
            return resp
        if resp.status_code == 204 or not resp.content:
            return None
        try:
            return resp.json()
        except ValueError as e:
            raise ShakeLabError(f"{method} {url}: answer is not JSON: {resp.text[:200]!r}") from e

    def _get(self, path, **kw):
        return self.request("GET", path, **kw)

    def _post(self, path, body=None, **kw):
        return self.request("POST", path, json_body=body if body is not None else {}, **kw)

    # ------------------------------------------------------------------ service
    def health(self) -> dict:
        """``GET /api/v1/health`` (no auth)."""
        return self._get("/api/v1/health")

    def openapi(self) -> dict:
        """``GET /api/v1/openapi.json`` (no auth)."""
        return self._get("/api/v1/openapi.json")

    def metrics(self) -> str:
        """``GET /metrics``: Prometheus text."""
        return self.request("GET", "/metrics", raw=True).text

    def whoami(self) -> dict:
        """``GET /api/v1/whoami`` → ``{"name", "role"}`` of this client's token."""
        return self._get("/api/v1/whoami")

    def table(self) -> dict:
        """``GET /api/v1/table``: state, current job, approved identification, loop figures."""
        return self._get("/api/v1/table")

    def tables(self) -> dict:
        """``GET /api/v1/tables``: the shake tables of the server's archive (a fleet shares one),
        ``{"this_table": NAME, "items": [{"name", "this_server", "specs", "identifications",
        "runs", "last_activity_at"}]}``."""
        return self._get("/api/v1/tables")

    def reset_table(self) -> dict:
        """``POST /api/v1/table/reset`` (operator): clear a fault; 409 if not in fault."""
        return self._post("/api/v1/table/reset")

    # ------------------------------------------------------------------ specs
    def create_spec(self, spec: dict) -> Spec:
        """``POST /api/v1/specs`` (operator) → 201; 422 ValidationError names the bad fields."""
        return Spec(self._post("/api/v1/specs", spec))

    def list_specs(self, limit: int = 50, offset: int = 0, table: str | None = None) -> dict:
        """``GET /api/v1/specs`` → ``{"items", "total", "limit", "offset"}``: this server's
        table's specs, or ``table="*"`` every table's in a shared archive, or one table's."""
        page = self._get("/api/v1/specs", params={"limit": limit, "offset": offset, "table": table})
        page["items"] = [Spec(s) for s in page.get("items", [])]
        return page

    def iter_specs(self, page_size: int = 100) -> Iterable[Spec]:
        """Every spec, following pagination."""
        yield from self._iter(self.list_specs, page_size)

    def get_spec(self, spec_id: int) -> Spec:
        return Spec(self._get(f"/api/v1/specs/{int(spec_id)}"))

    def delete_spec(self, spec_id: int) -> None:
        """``DELETE /api/v1/specs/{id}`` (operator) → 204; 409 Conflict if a run uses it."""
        self.request("DELETE", f"/api/v1/specs/{int(spec_id)}")

    # ------------------------------------------------------------------ identifications
    def start_identification(self, request: dict | None = None, **fields) -> Identification:
        """``POST /api/v1/identifications`` (operator) → 202 queued. ``request`` and keyword
        fields (blocks, block_duration_s, band_hz, amplitude_v, estimator (ESTIMATORS),
        excitation (EXCITATIONS), shaped_corner_hz, rest_duration_s, duty_cycle, simulation)
        are merged; omitted ones take the server's defaults."""
        body = dict(request or {})
        body.update({k: v for k, v in fields.items() if v is not None})
        return Identification(self._post("/api/v1/identifications", body))

    def list_identifications(self, limit: int = 50, offset: int = 0,
                             table: str | None = None) -> dict:
        page = self._get("/api/v1/identifications",
                         params={"limit": limit, "offset": offset, "table": table})
        page["items"] = [Identification(s) for s in page.get("items", [])]
        return page

    def iter_identifications(self, page_size: int = 100) -> Iterable[Identification]:
        yield from self._iter(self.list_identifications, page_size)

    def get_identification(self, ident_id: int) -> Identification:
        return Identification(self._get(f"/api/v1/identifications/{int(ident_id)}"))

    def identification_frf(self, ident_id: int, decimate: int | None = None) -> Frf:
        """``GET /api/v1/identifications/{id}/frf``: AF, FRF, IF, voltage FRF (complex arrays)
        and coherence; 409 unless completed."""
        body = self._get(f"/api/v1/identifications/{int(ident_id)}/frf",
                         params={"decimate": decimate}, timeout_s=max(self.timeout_s, 30))
        return Frf.from_json(body)

    def approve_identification(self, ident_id: int) -> Identification:
        """``POST /api/v1/identifications/{id}/approve`` (engineer); 409 unless completed."""
        return Identification(self._post(f"/api/v1/identifications/{int(ident_id)}/approve"))

    # ------------------------------------------------------------------ runs
    def start_run(self, spec_id: int, identification_id: int | None = None, *,
                  simulation: dict | None = None, pace: str | None = None,
                  level_db: float | None = None, pre_runs: list[float] | None = None) -> Run:
        """``POST /api/v1/runs`` (operator) → 202 queued. 409 Conflict when the table is busy or
        in fault or no identification is approved; 404 NotFound for an unknown spec; 422 when the
        reference does not fit the table at ``level_db`` (default the spec's). ``pre_runs``: the
        levels (dB) of low-level runs that refine the drive before the full-level one."""
        body: dict[str, Any] = {"spec_id": int(spec_id)}
        if level_db is not None:
            body["level_db"] = float(level_db)
        if pre_runs:
            body["pre_runs"] = [{"level_db": float(x)} for x in pre_runs]
        if identification_id is not None:
            body["identification_id"] = int(identification_id)
        if simulation is not None:
            body["simulation"] = simulation
        if pace is not None:
            body["pace"] = pace
        return Run(self._post("/api/v1/runs", body))

    def prediction(self, spec_id: int, identification_id: int | None = None,
                   level_db: float | None = None) -> dict:
        """``GET /api/v1/specs/{id}/prediction``: peaks against limits, margins, ``feasible``."""
        return self._get(f"/api/v1/specs/{int(spec_id)}/prediction",
                         params={"identification_id": identification_id, "level_db": level_db})

    def list_runs(self, limit: int = 50, offset: int = 0, spec_id: int | None = None,
                  table: str | None = None) -> dict:
        page = self._get("/api/v1/runs", params={"limit": limit, "offset": offset,
                                                 "spec_id": spec_id, "table": table})
        page["items"] = [Run(s) for s in page.get("items", [])]
        return page

    def iter_runs(self, spec_id: int | None = None, page_size: int = 100) -> Iterable[Run]:
        yield from self._iter(lambda limit, offset: self.list_runs(limit, offset, spec_id), page_size)

    def get_run(self, run_id: int) -> Run:
        return Run(self._get(f"/api/v1/runs/{int(run_id)}"))

    def delete_run_signals(self, run_id: int) -> None:
        """``DELETE /api/v1/runs/{id}`` (engineer) → 204: the run's signals are deleted, the run,
        its metrics and an audit entry stay; 409 while it runs or for another table's run."""
        self.request("DELETE", f"/api/v1/runs/{int(run_id)}")

    def export_run(self, run_id: int, format: str = "netcdf") -> bytes:
        """``GET /api/v1/runs/{id}/export?format=netcdf``: a netCDF-4 file (signals on ``time``
        with units, the test conditions as attributes) for netCDF4-python or xarray."""
        return self.request("GET", f"/api/v1/runs/{int(run_id)}/export", params={"format": format},
                            timeout_s=max(self.timeout_s, 60), raw=True).content

    def run_report_html(self, run_id: int) -> str:
        """``GET /api/v1/runs/{id}/report``: the run's test report, one self-contained HTML page
        (conditions, the server's verdict, time histories, TRS/RRS, PSD, error spectrum); 409
        until the run has finished, 410 once its signals were deleted."""
        resp = self.request("GET", f"/api/v1/runs/{int(run_id)}/report",
                            timeout_s=max(self.timeout_s, 60), raw=True)
        resp.encoding = "utf-8"
        return resp.text

    def save_run_report(self, run_id: int, out: str | Path | None = None) -> Path:
        """Saves the run's HTML report to ``out`` (a file, or a directory for
        ``run{ID}-report.html`` in it; default that name here) and returns the path."""
        html = self.run_report_html(run_id)
        path = Path(out) if out is not None else Path(f"run{int(run_id)}-report.html")
        if path.is_dir():
            path = path / f"run{int(run_id)}-report.html"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(html, encoding="utf-8")
        return path

    def export_identification(self, ident_id: int, format: str = "netcdf") -> bytes:
        """``GET /api/v1/identifications/{id}/export?format=netcdf``: the spectra on
        ``frequency`` (complex ones as NAME_real/NAME_imag) and the identified parameters."""
        return self.request("GET", f"/api/v1/identifications/{int(ident_id)}/export",
                            params={"format": format}, timeout_s=max(self.timeout_s, 60),
                            raw=True).content

    def abort_run(self, run_id: int) -> Run:
        """``POST /api/v1/runs/{id}/abort`` (operator) → 202 (the drive fades out); 409 if the run
        is not queued or running."""
        return Run(self._post(f"/api/v1/runs/{int(run_id)}/abort"))

    def run_signals(self, run_id: int, names: Iterable[str] | None = DEFAULT_SIGNALS,
                    decimate: int | None = None) -> Signals:
        """``GET /api/v1/runs/{id}/signals`` as numpy arrays; 409 unless the run has finished."""
        body = self._get(f"/api/v1/runs/{int(run_id)}/signals",
                         params={"names": _names(names), "decimate": decimate, "format": "json"},
                         timeout_s=max(self.timeout_s, 60))
        return Signals.from_json(body)

    def run_signals_csv(self, run_id: int, names: Iterable[str] | None = DEFAULT_SIGNALS,
                        decimate: int | None = None) -> str:
        """The same signals as the server's CSV text (header ``t_s,aref,a,...``)."""
        resp = self.request("GET", f"/api/v1/runs/{int(run_id)}/signals",
                            params={"names": _names(names), "decimate": decimate, "format": "csv"},
                            timeout_s=max(self.timeout_s, 60), raw=True)
        return resp.text

    # ------------------------------------------------------------------ jobs
    def refresh(self, job: Resource | dict) -> Resource:
        """The current state of a run or identification (by ``job.kind`` or ``job["type"]``)."""
        kind = _job_kind(job)
        return self.get_run(job["id"]) if kind == "run" else self.get_identification(job["id"])

    def wait(self, job: Resource | dict, timeout_s: float = 600, *,
             progress: Callable[[Resource, float | None], None] | None = None,
             poll_s: float = 0.2) -> Resource:
        """Poll a run or identification until its status is final and return its last state.

        ``progress(job, fraction)`` is called at each poll (fraction 0..1 or None when unknown;
        never decreasing, since the server may report 0 again while it archives a finished run).
        Raises :class:`WaitTimeout` (carrying the last state) after ``timeout_s``."""
        kind = _job_kind(job)
        final = Run.FINAL if kind == "run" else Identification.FINAL
        deadline = time.monotonic() + timeout_s
        cur = job if isinstance(job, Resource) else None
        best = None
        while True:
            cur = self.refresh(job if cur is None else cur)
            frac = cur.get("progress")
            if frac is None and cur.status == "running":
                try:
                    cj = (self.table() or {}).get("current_job") or {}
                    if cj.get("id") == cur.id and cj.get("type") == kind:
                        frac = cj.get("progress")
                except ShakeLabError:
                    frac = None
            if cur.status in final:
                frac = 1.0 if cur.status == "completed" else frac
            if frac is not None:
                best = frac = max(float(frac), best if best is not None else 0.0)
            if progress is not None:
                progress(cur, None if frac is None else float(frac))
            if cur.status in final:
                return cur
            if time.monotonic() >= deadline:
                raise WaitTimeout(f"{kind} {cur.id} still {cur.status} after {timeout_s} s", cur)
            time.sleep(poll_s)

    # ------------------------------------------------------------------ telemetry
    def telemetry_url(self, rate_hz: float | None = None) -> str:
        """The WebSocket URL of ``/api/v1/telemetry`` (``ws://`` for ``http://``)."""
        parts = urlsplit(self.base_url)
        scheme = "wss" if parts.scheme == "https" else "ws"
        query = urlencode({"rate_hz": rate_hz} if rate_hz is not None else {})
        return urlunsplit((scheme, parts.netloc, parts.path + "/api/v1/telemetry", query, ""))

    def telemetry(self, rate_hz: float | None = None, *, timeout_s: float | None = None):
        """Synchronous iterator over telemetry messages (see :class:`shakelab.telemetry.Telemetry`).
        Use as ``with client.telemetry(rate_hz=200) as tm: for msg in tm: ...``."""
        from .telemetry import Telemetry

        return Telemetry(self.telemetry_url(rate_hz), self.token, timeout_s=timeout_s,
                         connect_timeout_s=self.timeout_s)

    def atelemetry(self, rate_hz: float | None = None):
        """Async generator over telemetry messages: ``async for msg in client.atelemetry(): ...``."""
        from .telemetry import atelemetry

        return atelemetry(self.telemetry_url(rate_hz), self.token, connect_timeout_s=self.timeout_s)

    # ------------------------------------------------------------------ helpers
    @staticmethod
    def _iter(lister, page_size):
        offset = 0
        while True:
            page = lister(limit=page_size, offset=offset)
            items = page.get("items", [])
            yield from items
            offset += len(items)
            if not items or offset >= int(page.get("total", offset)):
                return


def _names(names):
    if names is None:
        return None
    if isinstance(names, str):
        return names
    return ",".join(names)


def _job_kind(job) -> str:
    kind = getattr(job, "kind", None)
    if kind in ("run", "identification"):
        return kind
    kind = job.get("type") if isinstance(job, dict) else None
    if kind in ("run", "identification"):
        return kind
    raise ValueError("cannot tell whether this job is a run or an identification; pass a Run or "
                     "Identification, or a dict with \"type\"")


def _problem_of(resp: requests.Response) -> dict:
    try:
        body = resp.json()
        if isinstance(body, dict):
            return body
    except ValueError:
        pass
    return {"title": resp.reason or "", "status": resp.status_code, "detail": resp.text[:500]}
