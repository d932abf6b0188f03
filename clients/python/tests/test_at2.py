"""AT2 reading (both header forms, on the two real records in /work/shared/data), writing and the
synthetic record generator."""

from pathlib import Path

import numpy as np
import pytest

from shakelab import at2

DATA = Path("/work/shared/data")
REPO_DATA = Path(__file__).resolve().parents[3] / "tests" / "data"


def record_path(name):
    for d in (REPO_DATA, DATA):
        if (d / name).exists():
            return d / name
    pytest.skip(f"{name} not available")


def test_old_header_form_elcentro():
    r = at2.parse(record_path("elcentro-1940-ns.at2").read_text())
    assert len(r.accel_g) == 1560 and r.dt_s == 0.02
    assert r.pga_m_s2 / at2.G_M_S2 == pytest.approx(0.319, abs=0.0015)  # README: 0.319 g
    assert r.accel_g[1] == pytest.approx(6.3e-3)


def test_new_header_form_rinaldi():
    r = at2.parse(record_path("northridge-1994-rinaldi-228.at2").read_text())
    assert len(r.accel_g) == 1991 and r.dt_s == 0.01
    assert r.pga_m_s2 / at2.G_M_S2 == pytest.approx(0.874, abs=0.0015)  # README: 0.874 g
    assert r.accel_g[0] == pytest.approx(-2.5560930e-3)


@pytest.mark.parametrize("new_header", [True, False])
def test_format_parse_round_trip(new_header):
    a = np.random.default_rng(5).standard_normal(23) * 0.1
    r = at2.parse(at2.format_at2(a, 0.005, "t", new_header=new_header))
    assert r.dt_s == 0.005
    np.testing.assert_allclose(r.accel_g, a, rtol=1e-7, atol=1e-12)  # E15.7 keeps 8 digits


def test_parse_errors_name_the_problem():
    with pytest.raises(ValueError, match="no AT2 header"):
        at2.parse("a\nb\nc\n1 2 3\n")
    with pytest.raises(ValueError, match="NPTS=10 but 3"):
        at2.parse("a\nb\nc\nNPTS= 10, DT= 0.01 SEC\n1 2 3\n")


def test_synthetic_record_peak_band_and_rest():
    dt, dur = 0.01, 8.0
    a = at2.synthetic(dur, dt, pga_g=0.1, seed=2, band_hz=(1.0, 12.0))
    assert len(a) == 800
    assert np.max(np.abs(a)) == pytest.approx(0.1, rel=1e-12)
    v = np.cumsum(a) * dt  # ends at rest: final velocity removed exactly
    assert abs(v[-1]) < 1e-12
    # most of the energy lies in the requested band
    f = np.fft.rfftfreq(len(a), dt)
    p = np.abs(np.fft.rfft(a)) ** 2
    assert p[(f >= 0.8) & (f <= 15)].sum() / p.sum() > 0.9
    np.testing.assert_array_equal(a, at2.synthetic(dur, dt, pga_g=0.1, seed=2, band_hz=(1.0, 12.0)))
