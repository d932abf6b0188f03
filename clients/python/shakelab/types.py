"""Resource wrappers: plain dicts that know what they are, and numpy views of the bulky data."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


class Resource(dict):
    """A JSON object answered by the server; ``kind`` says which collection it belongs to."""

    kind = "resource"

    @property
    def id(self) -> int:
        return int(self["id"])

    @property
    def status(self) -> str:
        return str(self.get("status", ""))


class Spec(Resource):
    kind = "spec"


class Identification(Resource):
    kind = "identification"
    FINAL = frozenset({"completed", "aborted", "failed", "interrupted"})


class Run(Resource):
    kind = "run"
    FINAL = frozenset({"completed", "aborted", "failed", "interrupted"})

    @property
    def rms_error_m_s2(self) -> float | None:
        m = self.get("metrics") or {}
        v = m.get("accel_error_rms_m_s2")
        return None if v is None else float(v)


@dataclass
class Signals:
    """Archived time histories of a run (``GET /runs/{id}/signals``), one float64 array each.

    ``dt_s`` is the sample interval after decimation; ``t`` the time vector from 0.
    """

    dt_s: float
    data: dict[str, np.ndarray]
    names: list[str] = field(default_factory=list)

    def __getitem__(self, name: str) -> np.ndarray:
        return self.data[name]

    def __contains__(self, name: str) -> bool:
        return name in self.data

    @property
    def samples(self) -> int:
        return max((len(v) for v in self.data.values()), default=0)

    @property
    def t(self) -> np.ndarray:
        if "t" in self.data:
            return self.data["t"]
        return np.arange(self.samples) * self.dt_s

    @classmethod
    def from_json(cls, body: dict) -> "Signals":
        sig = body.get("signals") or {}
        data = {k: np.asarray(v, dtype=np.float64) for k, v in sig.items()}
        names = list(body.get("names") or data.keys())
        return cls(dt_s=float(body.get("dt_s", 0.0)), data=data, names=names)


def _complex(obj) -> np.ndarray | None:
    if obj is None:
        return None
    if isinstance(obj, dict) and "re" in obj:
        return np.asarray(obj["re"], dtype=np.float64) + 1j * np.asarray(obj["im"], dtype=np.float64)
    if isinstance(obj, dict) and "magnitude" in obj:  # tolerated alternative form
        mag = np.asarray(obj["magnitude"], dtype=np.float64)
        ph = np.asarray(obj.get("phase_rad", obj.get("phase")), dtype=np.float64)
        return mag * np.exp(1j * ph)
    raise ValueError(f"unrecognised complex spectrum form: {list(obj)[:4]}")


@dataclass
class Frf:
    """Spectra of an identification (``GET /identifications/{id}/frf``) as complex numpy arrays.

    ``af`` (m/s^2)/N, ``frf`` (m/s^2)/(N/s), ``if_`` (N/s)/(m/s^2), ``voltage_frf`` (m/s^2)/V,
    ``coherence`` (0..1), all on ``freq_hz``.
    """

    freq_hz: np.ndarray
    af: np.ndarray | None
    frf: np.ndarray | None
    if_: np.ndarray | None
    coherence: np.ndarray | None
    voltage_frf: np.ndarray | None = None
    units: dict = field(default_factory=dict)

    @classmethod
    def from_json(cls, body: dict) -> "Frf":
        coh = body.get("coherence")
        return cls(
            freq_hz=np.asarray(body["freq_hz"], dtype=np.float64),
            af=_complex(body.get("af")),
            frf=_complex(body.get("frf")),
            if_=_complex(body.get("if")),
            coherence=None if coh is None else np.asarray(coh, dtype=np.float64),
            voltage_frf=_complex(body.get("voltage_frf")),
            units=dict(body.get("units") or {}),
        )

    def function(self, name: str) -> np.ndarray | None:
        """One spectrum by its API name: af, frf, if, voltage_frf or coherence."""
        return {"af": self.af, "frf": self.frf, "if": self.if_, "voltage_frf": self.voltage_frf,
                "coherence": self.coherence}[name]
