#!/usr/bin/python3
"""Draws the PNG counterparts of the paper's Figs 8-13 and 15-28 from the CSVs that
`shakelab reproduce` writes under DIR/csv/. Usage: plot_reproduce.py DIR  (writes DIR/figures/).
Debian's numpy + matplotlib only."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load(path):
    with open(path) as f:
        r = csv.reader(f)
        head = next(r)
        data = np.array([[float(x) for x in row] for row in r])
    return {h: data[:, i] for i, h in enumerate(head)}


def cplx(d, name):
    return d[name + "_re"] + 1j * d[name + "_im"]


def bode(ax_mag, ax_ph, f, curves, title, unit):
    for label, h, style in curves:
        ax_mag.semilogy(f, np.abs(h), style, label=label, lw=1)
        ax_ph.plot(f, np.degrees(np.angle(h)), style, lw=1)
    ax_mag.set_title(title)
    ax_mag.set_ylabel("|H| " + unit)
    ax_ph.set_ylabel("phase (deg)")
    ax_ph.set_xlabel("frequency (Hz)")
    ax_mag.legend()
    for a in (ax_mag, ax_ph):
        a.grid(True, alpha=0.3)
        a.set_xlim(0, 100)


def fig_response(out, name, d, key, model_key, title, unit, ident_label):
    sel = (d["f_hz"] > 0) & (d["f_hz"] <= 100)
    f = d["f_hz"][sel]
    fig, (a, b) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    bode(a, b, f, [(ident_label, cplx(d, key)[sel], "-"), ("analytical", cplx(d, model_key)[sel], "--")],
         title, unit)
    fig.tight_layout()
    fig.savefig(os.path.join(out, name), dpi=110)
    plt.close(fig)


def spectrum(x, dt):
    n = len(x)
    X = np.abs(np.fft.rfft(x)) * 2.0 / n
    return np.fft.rfftfreq(n, dt), X


def fig_time_freq(out, name, t, series, title, ylabel, zoom=None):
    fig, (a, b) = plt.subplots(2, 1, figsize=(9, 6))
    dt = t[1] - t[0]
    for label, x, style in series:
        a.plot(t, x, style, label=label, lw=0.7)
        f, X = spectrum(x, dt)
        sel = f <= 100
        b.semilogy(f[sel], X[sel] + 1e-12, style, label=label, lw=0.7)
    if zoom:
        a.set_xlim(*zoom)
    a.set_title(title)
    a.set_xlabel("time (s)")
    a.set_ylabel(ylabel)
    b.set_xlabel("frequency (Hz)")
    b.set_ylabel("amplitude spectrum")
    a.legend(loc="upper right")
    for ax in (a, b):
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, name), dpi=110)
    plt.close(fig)


def main(d):
    csvd = os.path.join(d, "csv")
    out = os.path.join(d, "figures")
    os.makedirs(out, exist_ok=True)
    nf = load(os.path.join(csvd, "identification_noise_free.csv"))
    ny = load(os.path.join(csvd, "identification_noisy.csv"))
    fig_response(out, "fig08_af_noise_free.png", nf, "af", "af_model", "AF = a/F (H1, noise-free)", "(m/s^2)/N", "identified H1")
    fig_response(out, "fig09_frf_noise_free.png", nf, "frf", "frf_model", "FRF = a/(dF/dt) (noise-free)", "(m/s^2)/(N/s)", "identified H1")
    fig_response(out, "fig10_if_noise_free.png", nf, "if", "if_model", "IF = 1/FRF (noise-free)", "(N/s)/(m/s^2)", "identified H1")
    fig_response(out, "fig11_frf_noisy.png", ny, "frf", "frf_model", "FRF with noise (Hv)", "(m/s^2)/(N/s)", "identified Hv")
    fig_response(out, "fig12_if_noisy.png", ny, "if", "if_model", "IF with noise (Hv)", "(N/s)/(m/s^2)", "identified Hv")
    fig_response(out, "fig_classical_voltage_frf.png", nf, "volt", "volt_model", "a/u (H1), classical method", "(m/s^2)/V", "identified H1")
    fig, ax = plt.subplots(figsize=(8, 4))
    sel = (nf["f_hz"] > 0) & (nf["f_hz"] <= 100)
    ax.plot(nf["f_hz"][sel], nf["coherence"][sel], label="noise-free")
    ax.plot(ny["f_hz"][sel], ny["coherence"][sel], label="with noise")
    ax.set_title("Coherence F -> a (Fig 13)")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylim(0, 1.05)
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig13_coherence.png"), dpi=110)
    plt.close(fig)

    def scen(name):
        p = os.path.join(csvd, "time_%s.csv" % name)
        return load(p) if os.path.exists(p) else None

    s = scen("fl_no_tvc")
    if s is not None:
        t = s["t_s"]
        fig_time_freq(out, "fig15_spool_fl_no_tvc.png", t, [("y_des (Eq 19)", s["y_des_m"], "-"), ("spool", s["spool_m"], "--")],
                      "Spool: desired vs achieved, FL without TVC", "m", zoom=(0.5, 0.7))
        fig_time_freq(out, "fig16_dp_fl_no_tvc.png", t, [("dp_des (drive)", s["drive"], "-"), ("imposed", s["dp_n_s"], "--")],
                      "Pressure-force derivative, FL without TVC", "N/s", zoom=(0.5, 0.7))
        fig_time_freq(out, "fig17_accel_fl_no_tvc.png", t, [("a_ref", s["a_ref_m_s2"], "-"), ("a", s["a_m_s2"], "--")],
                      "Acceleration, FL without TVC (until the stroke interlock)", "m/s^2")
        fig_time_freq(out, "fig18_error_fl_no_tvc.png", t, [("a_ref - a", s["err_m_s2"], "-")], "Acceleration error, FL without TVC", "m/s^2")
    for prefix, name, title in [("19", "fl_tvc", "FL + TVC (1, 0.5, 0.25), noise-free"),
                                ("22", "fl_tvc_noise", "FL + TVC (1, 0.5, 0.25), with noise"),
                                ("25", "fl_tvc_noise_high_gains", "FL + TVC (3, 2, 1), with noise")]:
        s = scen(name)
        if s is None:
            continue
        t = s["t_s"]
        n = int(prefix)
        if name != "fl_tvc_noise_high_gains":
            fig_time_freq(out, "fig%02d_dp_%s.png" % (n, name), t, [("dp_des (drive)", s["drive"], "-"), ("imposed", s["dp_n_s"], "--")],
                          "Pressure-force derivative, " + title, "N/s", zoom=(8, 8.2))
            n += 1
        fig_time_freq(out, "fig%02d_accel_%s.png" % (n, name), t, [("a_ref", s["a_ref_m_s2"], "-"), ("a", s["a_m_s2"], "--")],
                      "Acceleration, " + title, "m/s^2")
        fig_time_freq(out, "fig%02d_error_%s.png" % (n + 1, name), t, [("a_ref - a", s["err_m_s2"], "-")], "Acceleration error, " + title, "m/s^2")
    c1, new = scen("classical_iter1"), scen("fl_tvc")
    c5 = scen("classical_iter5")
    if c1 is not None and new is not None:
        t = c1["t_s"]
        series = [("a_ref", c1["a_ref_m_s2"], "-"), ("classical iter 1", c1["a_m_s2"], "--"), ("FL+TVC", new["a_m_s2"], ":")]
        fig_time_freq(out, "fig27_accel_classical_vs_new.png", t, series, "Acceleration: classical (1st iteration) vs new", "m/s^2", zoom=(8, 9))
        series = [("classical iter 1", c1["err_m_s2"], "-")]
        if c5 is not None:
            series.append(("classical iter 5", c5["err_m_s2"], "-"))
        series.append(("FL+TVC", new["err_m_s2"], "-"))
        fig_time_freq(out, "fig28_error_classical_vs_new.png", t, series, "Acceleration error: classical vs new", "m/s^2")
    # Issue 8: error spectra of the paper-faithful vs the improved variant, same scenario.
    for name, title in [("fl_tvc", "noise-free, gains (1, 0.5, 0.25)"),
                        ("fl_tvc_noise", "with noise, gains (1, 0.5, 0.25)"),
                        ("fl_tvc_noise_high_gains", "with noise, gains (3, 2, 1)")]:
        p, q = scen(name), scen("improved_" + name)
        if p is None or q is None:
            continue
        fig, ax = plt.subplots(figsize=(9, 4.5))
        dt = p["t_s"][1] - p["t_s"][0]
        for label, x, style in [("paper-faithful", p["err_m_s2"], "-"), ("improved", q["err_m_s2"], "-")]:
            f, X = spectrum(x, dt)
            sel = f <= 100
            ax.semilogy(f[sel], X[sel] + 1e-12, style, label="%s (rms %.4f)" % (label, np.sqrt(np.mean(x ** 2))), lw=0.7)
        ax.set_title("Acceleration error spectrum, paper-faithful vs improved, " + title)
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel("amplitude spectrum (m/s^2)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left")
        fig.tight_layout()
        fig.savefig(os.path.join(out, "improved_error_spectrum_%s.png" % name), dpi=110)
        plt.close(fig)
    print("figures written to", out)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_reproduce.py DIR")
    main(sys.argv[1])
