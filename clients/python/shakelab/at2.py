"""PEER NGA ``.AT2`` acceleration records: read (both header forms), write, and synthesise.

An AT2 file has three free-text lines, a header line with the number of points and the time step
(older form ``1560    0.0200    NPTS, DT``; newer form ``NPTS=   1991, DT= 0.0100 SEC``), then the
accelerations in g, several per line.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

G_M_S2 = 9.80665  #: standard gravity, the unit of AT2 records

_NEW = re.compile(r"NPTS\s*=\s*(\d+)\s*,?\s*DT\s*=\s*([0-9.eE+-]+)", re.IGNORECASE)
_OLD = re.compile(r"^\s*(\d+)\s+([0-9.eE+-]+)\s+NPTS\s*,\s*DT", re.IGNORECASE)


@dataclass
class Record:
    title: str
    dt_s: float
    accel_g: np.ndarray

    @property
    def accel_m_s2(self) -> np.ndarray:
        return self.accel_g * G_M_S2

    @property
    def pga_m_s2(self) -> float:
        return float(np.max(np.abs(self.accel_m_s2))) if self.accel_g.size else 0.0

    @property
    def duration_s(self) -> float:
        return self.dt_s * len(self.accel_g)


def parse(text: str) -> Record:
    """Parse AT2 text; raises ValueError naming the problem (no header, count mismatch)."""
    lines = text.splitlines()
    for i, line in enumerate(lines[:10]):
        m = _NEW.search(line) or _OLD.search(line)
        if m:
            npts, dt = int(m.group(1)), float(m.group(2))
            values = np.array([float(v) for l in lines[i + 1:] for v in l.split()], dtype=np.float64)
            if len(values) < npts:
                raise ValueError(f"AT2 header says NPTS={npts} but {len(values)} values follow")
            if not dt > 0:
                raise ValueError(f"AT2 header DT={dt} is not positive")
            return Record(title=" / ".join(l.strip() for l in lines[:min(i, 2)]), dt_s=dt,
                          accel_g=values[:npts])
    raise ValueError("no AT2 header line (NPTS=..., DT=... or 'N DT NPTS, DT') in the first 10 lines")


def format_at2(accel_g: np.ndarray, dt_s: float, title: str = "ShakeLab synthetic record",
               new_header: bool = True) -> str:
    """AT2 text for ``accel_g`` (in g) sampled at ``dt_s``, five values a line."""
    a = np.asarray(accel_g, dtype=np.float64)
    head = ["PEER NGA STRONG MOTION DATABASE RECORD", title, "ACCELERATION TIME SERIES IN UNITS OF G"]
    head.append(f"NPTS= {len(a):6d}, DT= {dt_s:.4f} SEC" if new_header
                else f"{len(a)}    {dt_s:.4f}    NPTS, DT")
    body = ["".join(f"{v:15.7E}" for v in a[i:i + 5]) for i in range(0, len(a), 5)]
    return "\n".join(head + body) + "\n"


def synthetic(duration_s: float = 8.0, dt_s: float = 0.01, pga_g: float = 0.1, seed: int = 1,
              band_hz: tuple[float, float] = (1.0, 12.0)) -> np.ndarray:
    """A small synthetic ground motion in g: gaussian noise shaped to ``band_hz`` (cosine tapers
    outside), under a build-up / strong phase / decay envelope, zero mean velocity removed by the
    band-pass itself, scaled to ``pga_g``. Deterministic for a given seed."""
    n = int(round(duration_s / dt_s))
    rng = np.random.default_rng(seed)
    spec = np.fft.rfft(rng.standard_normal(n))
    f = np.fft.rfftfreq(n, dt_s)
    f0, f1 = band_hz
    gain = np.ones_like(f)
    lo = f < f0
    gain[lo] = 0.5 * (1 - np.cos(np.pi * np.clip(f[lo] / f0, 0, 1))) ** 2
    hi = f > f1
    gain[hi] = np.clip(1 - (f[hi] - f1) / f1, 0, 1) ** 2
    a = np.fft.irfft(spec * gain, n)
    t = np.arange(n) * dt_s
    t1, t2 = 0.15 * duration_s, 0.5 * duration_s
    env = np.where(t < t1, (t / t1) ** 2, np.where(t < t2, 1.0, np.exp(-3.0 * (t - t2) / (duration_s - t2))))
    a = a * env
    # The envelope's end leaves a residual velocity; remove it with a half-cosine ramp so the
    # record ends at rest.
    v_end = np.sum(a) * dt_s
    w = np.sin(np.pi * t / duration_s) ** 2
    a = a - v_end * w / (np.sum(w) * dt_s)
    return a * (pga_g / np.max(np.abs(a)))
