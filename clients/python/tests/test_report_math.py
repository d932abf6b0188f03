"""The report's signal processing against analytical values."""

import numpy as np
import pytest

from shakelab.report import running_rms, welch_psd


def test_welch_psd_integrates_to_variance_of_white_noise():
    dt = 1e-3
    x = np.random.default_rng(1).standard_normal(200_000) * 0.7
    f, p = welch_psd(x, dt, segment_s=1.0)
    df = f[1] - f[0]
    assert np.sum(p) * df == pytest.approx(0.49, rel=0.02)
    # white: flat at sigma^2 / (fs/2)
    assert np.median(p[10:-10]) == pytest.approx(0.49 / 500, rel=0.05)


def test_welch_psd_sine_power_at_its_frequency():
    dt, fsin, amp = 1e-3, 50.0, 2.0
    t = np.arange(100_000) * dt
    f, p = welch_psd(amp * np.sin(2 * np.pi * fsin * t), dt, segment_s=1.0)
    df = f[1] - f[0]
    k = int(round(fsin / df))
    assert f[np.argmax(p)] == pytest.approx(fsin)
    assert np.sum(p[k - 3:k + 4]) * df == pytest.approx(amp ** 2 / 2, rel=1e-3)


def test_running_rms_matches_direct_windows():
    x = np.random.default_rng(2).standard_normal(500)
    r = running_rms(x, 40)
    for i in (0, 10, 39, 40, 200, 499):
        lo = max(0, i + 1 - 40)
        assert r[i] == pytest.approx(np.sqrt(np.mean(x[lo:i + 1] ** 2)), rel=1e-9)
