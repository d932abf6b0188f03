"""Universal File Format dataset 58 (function at nodal DOF), ASCII, for identified spectra.

Layout per the UFF specification (I-DEAS): two ``-1``/``58`` delimiter lines, five 80-column ID
lines, record 6 ``(2(I5,I10),2(1X,10A1,I10,I4))``, record 7 ``(3I10,3E13.5)``, records 8-11
``(I10,3I5,2(1X,20A1))`` for the abscissa, ordinate numerator, ordinate denominator and z axis,
then the data: complex double even-spaced ``4E20.12`` (two values a line), uneven ``E13.5,2E20.12``;
real double even ``4E20.12``, uneven ``2(E13.5,E20.12)``.
"""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass

import numpy as np

# Function types (record 6, field 1) and specific data types (records 8-11, field 1).
FT_FRF = 4
FT_COHERENCE = 6
DT_UNKNOWN, DT_GENERAL, DT_FORCE_EXCITATION, DT_ACCEL, DT_FREQUENCY, DT_VOLTAGE = 0, 1, 13, 12, 18, 0


@dataclass
class Axis:
    """Records 8-11: data type, unit exponents (length, force, temperature), label, units."""

    data_type: int = DT_GENERAL
    length_exp: int = 0
    force_exp: int = 0
    temp_exp: int = 0
    label: str = "NONE"
    units: str = "NONE"

    def line(self) -> str:
        return (f"{self.data_type:10d}{self.length_exp:5d}{self.force_exp:5d}{self.temp_exp:5d}"
                f" {self.label[:20]:<20s} {self.units[:20]:<20s}")


NONE_AXIS = Axis(DT_UNKNOWN, 0, 0, 0, "NONE", "NONE")
FREQ_AXIS = Axis(DT_FREQUENCY, 0, 0, 0, "Frequency", "Hz")

#: numerator / denominator axes of the ShakeLab spectra (AF, FRF, IF, voltage FRF), SI units.
AXES = {
    "af": (Axis(DT_ACCEL, 1, 0, 0, "Acceleration", "m/s^2"), Axis(DT_FORCE_EXCITATION, 0, 1, 0, "Force", "N")),
    "frf": (Axis(DT_ACCEL, 1, 0, 0, "Acceleration", "m/s^2"), Axis(DT_GENERAL, 0, 1, 0, "Force rate", "N/s")),
    "if": (Axis(DT_GENERAL, 0, 1, 0, "Force rate", "N/s"), Axis(DT_ACCEL, 1, 0, 0, "Acceleration", "m/s^2")),
    "voltage_frf": (Axis(DT_ACCEL, 1, 0, 0, "Acceleration", "m/s^2"), Axis(DT_VOLTAGE, 0, 0, 0, "Voltage", "V")),
    "coherence": (Axis(DT_GENERAL, 0, 0, 0, "Coherence", "NONE"), NONE_AXIS),
}
#: response / reference entity names (10 characters) per spectrum.
ENTITIES = {"af": ("TABLE_ACC", "ACT_FORCE"), "frf": ("TABLE_ACC", "FORCE_RATE"),
            "if": ("FORCE_RATE", "TABLE_ACC"), "voltage_frf": ("TABLE_ACC", "SV_VOLT"),
            "coherence": ("TABLE_ACC", "ACT_FORCE")}


def _id_line(text: str) -> str:
    return (text or "NONE")[:80]


def _evenly_spaced(x: np.ndarray) -> bool:
    if len(x) < 3:
        return True
    d = np.diff(x)
    return bool(np.all(np.abs(d - d[0]) <= 1e-9 * max(abs(d[0]), 1e-300) + 1e-12 * np.max(np.abs(x))))


def dataset58(freq_hz: np.ndarray, values: np.ndarray, *, name: str, description: str,
              function_id: int = 1, date: _dt.datetime | None = None, id2: str = "NONE") -> str:
    """One dataset 58 (ASCII, double precision) for spectrum ``name`` (a key of :data:`AXES`)
    sampled at ``freq_hz``; complex ``values`` give ordinate type 6, real ones type 4."""
    x = np.asarray(freq_hz, dtype=np.float64)
    y = np.asarray(values)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"freq_hz {x.shape} and values {y.shape} must be equal 1-D shapes")
    is_complex = np.iscomplexobj(y)
    even = _evenly_spaced(x)
    date = date or _dt.datetime.now(_dt.timezone.utc)
    resp, ref = ENTITIES[name]
    num, den = AXES[name]
    ftype = FT_COHERENCE if name == "coherence" else FT_FRF
    x0 = float(x[0]) if len(x) else 0.0
    dx = float(x[1] - x[0]) if len(x) > 1 else 0.0
    lines = [f"{-1:6d}", f"{58:6d}",
             _id_line(description), _id_line(id2),
             _id_line(date.strftime("%d-%b-%y %H:%M:%S").upper()),
             _id_line("ShakeLab"), _id_line("NONE"),
             f"{ftype:5d}{function_id:10d}{1:5d}{0:10d} {resp:<10.10s}{1:10d}{1:4d} {ref:<10.10s}{1:10d}{1:4d}",
             f"{6 if is_complex else 4:10d}{len(x):10d}{1 if even else 0:10d}"
             f"{(x0 if even else 0.0):13.5E}{(dx if even else 0.0):13.5E}{0.0:13.5E}",
             FREQ_AXIS.line(), num.line(), den.line(), NONE_AXIS.line()]
    if is_complex:
        if even:
            flat = np.column_stack([y.real, y.imag]).ravel()
            lines += ["".join(f"{v:20.12E}" for v in flat[i:i + 4]) for i in range(0, len(flat), 4)]
        else:
            lines += [f"{xi:13.5E}{yi.real:20.12E}{yi.imag:20.12E}" for xi, yi in zip(x, y)]
    else:
        y = y.astype(np.float64)
        if even:
            lines += ["".join(f"{v:20.12E}" for v in y[i:i + 4]) for i in range(0, len(y), 4)]
        else:
            pairs = [f"{xi:13.5E}{yi:20.12E}" for xi, yi in zip(x, y)]
            lines += ["".join(pairs[i:i + 2]) for i in range(0, len(pairs), 2)]
    lines.append(f"{-1:6d}")
    return "\n".join(lines) + "\n"


def write_uff58(frf, functions=("frf", "if"), *, title: str = "ShakeLab identification") -> str:
    """UFF text with one dataset 58 per requested spectrum of a :class:`shakelab.Frf`."""
    out = []
    for k, name in enumerate(functions, start=1):
        y = frf.function(name)
        if y is None:
            raise ValueError(f"the identification has no '{name}' spectrum")
        unit = frf.units.get(name, "")
        out.append(dataset58(frf.freq_hz, y, name=name, function_id=k,
                             description=f"{title}: {name.upper()} {unit}".strip()))
    return "".join(out)


def write_csv(frf, functions=("frf", "if")) -> str:
    """CSV: ``freq_hz`` then ``<name>_re,<name>_im`` per complex spectrum (``coherence`` real)."""
    cols, header = [frf.freq_hz], ["freq_hz"]
    for name in functions:
        y = frf.function(name)
        if y is None:
            raise ValueError(f"the identification has no '{name}' spectrum")
        if np.iscomplexobj(y):
            cols += [y.real, y.imag]
            header += [f"{name}_re", f"{name}_im"]
        else:
            cols.append(y)
            header.append(name)
    rows = np.column_stack(cols)
    return ",".join(header) + "\n" + "\n".join(",".join(f"{v:.12g}" for v in r) for r in rows) + "\n"
