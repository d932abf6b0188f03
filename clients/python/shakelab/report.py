"""PNG reports of runs and identifications (matplotlib, Agg backend: no display needed)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .helpers import conditions_text, run_verdict  # noqa: E402


def welch_psd(x: np.ndarray, dt_s: float, segment_s: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """One-sided power spectral density (units²/Hz) by Welch's method: Hann window, 50 % overlap,
    segments of ``segment_s`` (shortened to the record). Integrates (sum*df) to the variance."""
    x = np.asarray(x, dtype=np.float64)
    n = len(x)
    nseg = max(8, min(n, int(round(segment_s / dt_s))))
    if n < nseg:
        nseg = n
    w = np.hanning(nseg)
    step = max(1, nseg // 2)
    starts = range(0, n - nseg + 1, step)
    acc = np.zeros(nseg // 2 + 1)
    count = 0
    for s in starts:
        seg = x[s:s + nseg]
        seg = seg - seg.mean()
        acc += np.abs(np.fft.rfft(seg * w)) ** 2
        count += 1
    psd = acc / (max(count, 1) * np.sum(w ** 2) / dt_s)
    psd[1:-1 if nseg % 2 == 0 else None] *= 2.0
    return np.fft.rfftfreq(nseg, dt_s), psd


def running_rms(x: np.ndarray, window: int) -> np.ndarray:
    """RMS over a trailing window of ``window`` samples (shorter at the start)."""
    x2 = np.concatenate([[0.0], np.cumsum(np.asarray(x, dtype=np.float64) ** 2)])
    idx = np.arange(1, len(x) + 1)
    lo = np.maximum(0, idx - window)
    return np.sqrt((x2[idx] - x2[lo]) / (idx - lo))


def run_report(run: dict, spec: dict | None, signals, out_dir: str | Path) -> list[Path]:
    """Write the plots of a finished run into ``out_dir``: ``accel.png`` (reference vs measured,
    whole run and a 1 s zoom), ``error_time.png`` (error with its 0.5 s running RMS against the
    acceptance threshold), ``error_spectrum.png`` (PSD of reference, measured and error) and
    ``run.json``. Returns the paths written."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t, dt = signals.t, signals.dt_s
    aref, a = signals["aref"], signals["a"]
    err = aref - a  # CONTRACT.md: err = aref - a (the archive's err channel, recomputed)
    metrics = run.get("metrics") or {}
    acceptance = ((spec or {}).get("spec") or spec or {}).get("acceptance") or {}
    threshold = acceptance.get("accel_error_rms_m_s2")
    verdict, why = run_verdict(run)
    title = f"run {run.get('id')} — spec {run.get('spec_id')} ({(spec or {}).get('name', '')}), " \
            f"{run.get('status')}" + (f" — {verdict}" if verdict else "") + (f": {why}" if why else "")
    # Every figure carries its test conditions: a PNG read alone must say what was tested.
    conditions = conditions_text(run, spec)
    paths = []

    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(11, 7), constrained_layout=True)
    ax1.plot(t, aref, lw=0.7, label="reference a_ref")
    ax1.plot(t, a, lw=0.7, alpha=0.8, label="measured a")
    ax1.set(xlabel="time (s)", ylabel="acceleration (m/s²)", title=title)
    ax1.legend(loc="upper right")
    ax1.grid(alpha=0.3)
    mid = t[len(t) // 2] if len(t) else 0.0
    sel = (t >= mid - 0.5) & (t <= mid + 0.5)
    ax2.plot(t[sel], aref[sel], lw=1.0, label="a_ref")
    ax2.plot(t[sel], a[sel], lw=1.0, ls="--", label="a")
    ax2.set(xlabel="time (s)", ylabel="acceleration (m/s²)", title="1 s around mid-run")
    ax2.legend(loc="upper right")
    ax2.grid(alpha=0.3)
    fig.suptitle(conditions, fontsize=9)
    paths.append(out / "accel.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(11, 4.5), constrained_layout=True)
    ax.plot(t, err, lw=0.5, color="tab:red", alpha=0.6, label="error a_ref − a")
    win = max(1, int(round(0.5 / dt))) if dt > 0 else 1
    ax.plot(t, running_rms(err, win), lw=1.5, color="k", label="running RMS (0.5 s)")
    if threshold is not None:
        ax.axhline(threshold, color="tab:orange", ls="--", label=f"acceptance {threshold:g} m/s²")
    rms = metrics.get("accel_error_rms_m_s2")
    head = (f"acceleration error — RMS {rms:.4g} m/s²" if rms is not None else "acceleration error") \
        + (f" — {verdict}" if verdict else "")
    ax.set(xlabel="time (s)", ylabel="error (m/s²)", title=f"{head}\n{conditions}")
    ax.legend(loc="upper right")
    ax.grid(alpha=0.3)
    paths.append(out / "error_time.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(11, 5), constrained_layout=True)
    top = 0.0
    for y, lab in ((aref, "reference"), (a, "measured"), (err, "error")):
        f, p = welch_psd(y, dt)
        ax.loglog(f[1:], np.sqrt(p[1:]), lw=1.0, label=lab)
        top = max(top, float(np.sqrt(p[1:].max())) if len(p) > 1 else 0.0)
    if top > 0:  # five decades below the largest line: the reference's out-of-band floor is noise
        ax.set_ylim(top * 1e-5, top * 3)
    for band in metrics.get("band_rms_error_m_s2") or []:
        lo, hi = band.get("band_hz", [None, None])
        if lo and hi:
            ax.axvspan(lo, hi, color="grey", alpha=0.06)
            ax.text(np.sqrt(lo * hi), ax.get_ylim()[1], f"{band.get('rms_m_s2', 0):.3g}",
                    ha="center", va="top", fontsize=8)
    ax.set(xlabel="frequency (Hz)", ylabel="ASD ((m/s²)/√Hz)",
           title="amplitude spectral density (Welch, Hann, 2 s); numbers: band RMS error (m/s²)")
    ax.set_xlim(left=max(0.1, 1.0 / (len(t) * dt) if len(t) else 0.1), right=min(1000, 0.5 / dt))
    ax.legend(loc="lower left")
    ax.grid(alpha=0.3, which="both")
    paths.append(out / "error_spectrum.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)

    paths.append(out / "run.json")
    paths[-1].write_text(json.dumps({"run": run, "spec": spec, "verdict": verdict, "why": why,
                                     "conditions": conditions}, indent=2, default=str))
    return paths


def _bode(ax_mag, ax_ph, f, h, label, unit):
    # Exact zeros are bins outside the identified band (the IF is band-limited): not plotted.
    h = np.where(np.abs(h) > 0, h, np.nan)
    ax_mag.loglog(f, np.abs(h), lw=1.0, label=label)
    ax_mag.set_ylabel(f"|{label}| ({unit})" if unit else f"|{label}|")
    ax_ph.semilogx(f, np.degrees(np.angle(h)), lw=1.0)
    ax_ph.set_ylabel("phase (°)")
    ax_ph.set_ylim(-185, 185)
    ax_ph.set_yticks([-180, -90, 0, 90, 180])
    for ax in (ax_mag, ax_ph):
        ax.grid(alpha=0.3, which="both")


def identification_report(ident: dict, frf, out_dir: str | Path) -> list[Path]:
    """Write ``<af|frf|if|voltage_frf>.png`` (magnitude and phase), ``coherence.png`` and
    ``identification.json`` into ``out_dir``. Returns the paths written."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    f = frf.freq_hz
    pos = f > 0
    band = (ident.get("quality") or {}).get("band_hz") or (ident.get("request") or {}).get("band_hz")
    paths = []
    names = {"af": "AF", "frf": "FRF", "if": "IF", "voltage_frf": "voltage FRF"}
    for key, label in names.items():
        h = frf.function(key)
        if h is None:
            continue
        fig, (am, ap) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True, constrained_layout=True)
        _bode(am, ap, f[pos], h[pos], label, frf.units.get(key, ""))
        if band:
            for ax in (am, ap):
                ax.axvspan(band[0], band[1], color="tab:green", alpha=0.05)
        am.set_title(f"identification {ident.get('id')} — {label}")
        ap.set_xlabel("frequency (Hz)")
        paths.append(out / f"{key}.png")
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)
    if frf.coherence is not None:
        q = ident.get("quality") or {}
        fig, ax = plt.subplots(figsize=(9, 4), constrained_layout=True)
        ax.semilogx(f[pos], frf.coherence[pos], lw=1.0)
        ax.set(xlabel="frequency (Hz)", ylabel="coherence γ²", ylim=(0, 1.05),
               title=f"identification {ident.get('id')} — coherence (min in band "
                     f"{q.get('min_coherence_in_band', float('nan')):.3g})")
        if band:
            ax.axvspan(band[0], band[1], color="tab:green", alpha=0.05)
        ax.grid(alpha=0.3, which="both")
        paths.append(out / "coherence.png")
        fig.savefig(paths[-1], dpi=110)
        plt.close(fig)
    paths.append(out / "identification.json")
    paths[-1].write_text(json.dumps(ident, indent=2, default=str))
    return paths
