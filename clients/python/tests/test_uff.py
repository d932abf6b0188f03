"""UFF dataset 58 writer, checked with an independent fixed-column reader written from the
format description (records 6-8 by column ranges, data by field widths)."""

import numpy as np
import pytest

from shakelab import Frf
from shakelab.uff import dataset58, write_csv, write_uff58


def read_uff58(text: str):
    """Independent reader: returns a list of datasets as dicts."""
    lines = text.split("\n")
    out, i = [], 0
    while i < len(lines):
        if lines[i] == "    -1" and i + 1 < len(lines) and lines[i + 1] == "    58":
            rec = lines[i + 2:i + 13]
            r6, r7 = rec[5], rec[6]
            d = {"id1": rec[0], "ftype": int(r6[0:5]), "fid": int(r6[5:15]), "version": int(r6[15:20]),
                 "load_case": int(r6[20:30]), "resp_name": r6[31:41].strip(), "resp_node": int(r6[41:51]),
                 "resp_dir": int(r6[51:55]), "ref_name": r6[56:66].strip(), "ref_node": int(r6[66:76]),
                 "ref_dir": int(r6[76:80]),
                 "otype": int(r7[0:10]), "n": int(r7[10:20]), "even": int(r7[20:30]),
                 "xmin": float(r7[30:43]), "dx": float(r7[43:56]), "z": float(r7[56:69]),
                 "axes": [(int(r[0:10]), int(r[10:15]), int(r[15:20]), int(r[20:25]), r[26:46].strip(),
                           r[47:67].strip()) for r in rec[7:11]], "widths": set()}
            j = i + 13
            vals = []
            while lines[j] != "    -1":
                ln = lines[j]
                d["widths"].add(len(ln))
                if d["even"]:
                    vals += [float(ln[k:k + 20]) for k in range(0, len(ln), 20)]
                elif d["otype"] == 6:
                    vals += [float(ln[0:13]), float(ln[13:33]), float(ln[33:53])]
                else:
                    for k in range(0, len(ln), 33):
                        vals += [float(ln[k:k + 13]), float(ln[k + 13:k + 33])]
                j += 1
            d["values"] = np.array(vals)
            d["all_lines"] = lines[i:j + 1]
            out.append(d)
            i = j + 1
        else:
            i += 1
    return out


def make_frf(n=37, even=True):
    f = np.linspace(0.0, 90.0, n) if even else np.geomspace(0.1, 100.0, n)
    s = 2j * np.pi * f
    af = (s ** 2 + 5 * s + 900) / ((s ** 2 + 9 * s + 4000) * 3000.0)
    frf = np.where(f > 0, af / np.where(s == 0, 1, s), 0)
    iff = np.where(f > 0, 1 / np.where(frf == 0, 1, frf), 0)
    coh = np.clip(0.5 + f / 200, 0, 1)
    return Frf(freq_hz=f, af=af, frf=frf, if_=iff, coherence=coh, voltage_frf=af * 1e5,
               units={"frf": "(m/s^2)/(N/s)", "if": "(N/s)/(m/s^2)"})


@pytest.mark.parametrize("even", [True, False])
def test_frf_and_if_round_trip_through_independent_reader(even):
    frf = make_frf(even=even)
    text = write_uff58(frf, ("frf", "if"), title="test")
    ds = read_uff58(text)
    assert [d["fid"] for d in ds] == [1, 2]
    for d, name, ref in zip(ds, ("frf", "if"), (frf.frf, frf.if_)):
        assert d["ftype"] == 4  # frequency response function
        assert d["otype"] == 6  # complex double
        assert d["n"] == len(frf.freq_hz)
        assert d["even"] == (1 if even else 0)
        assert name.upper() in d["id1"]
        if even:
            assert d["xmin"] == pytest.approx(0.0)
            assert d["dx"] == pytest.approx(90.0 / 36, rel=1e-5)  # E13.5 keeps 6 digits
            got = d["values"][0::2] + 1j * d["values"][1::2]
        else:
            x = d["values"][0::3]
            np.testing.assert_allclose(x, frf.freq_hz, rtol=1e-5)
            got = d["values"][1::3] + 1j * d["values"][2::3]
        # E20.12 keeps 13 significant digits
        np.testing.assert_allclose(got.real, ref.real, rtol=1e-11, atol=1e-300)
        np.testing.assert_allclose(got.imag, ref.imag, rtol=1e-11, atol=1e-300)
        assert d["axes"][0][0] == 18 and d["axes"][0][5] == "Hz"  # abscissa: frequency in Hz
        for line in d["all_lines"]:
            assert len(line) <= 80, line
    assert ds[0]["resp_name"] == "TABLE_ACC" and ds[0]["ref_name"] == "FORCE_RATE"
    assert ds[1]["resp_name"] == "FORCE_RATE" and ds[1]["ref_name"] == "TABLE_ACC"
    assert ds[0]["axes"][1][4] == "Acceleration" and ds[0]["axes"][2][4] == "Force rate"


def test_even_complex_data_has_two_values_per_line():
    frf = make_frf(n=5)
    d = read_uff58(write_uff58(frf, ("af",)))[0]
    # 5 complex values -> lines of 4,4,2 fields of 20 characters
    data_lines = d["all_lines"][13:-1]
    assert [len(l) for l in data_lines] == [80, 80, 40]


@pytest.mark.parametrize("even", [True, False])
def test_coherence_is_real_double(even):
    frf = make_frf(n=11, even=even)
    d = read_uff58(write_uff58(frf, ("coherence",)))[0]
    assert d["ftype"] == 6 and d["otype"] == 4
    vals = d["values"] if even else d["values"][1::2]
    np.testing.assert_allclose(vals, frf.coherence, rtol=1e-11)


def test_shape_mismatch_and_missing_function_raise():
    with pytest.raises(ValueError, match="shapes"):
        dataset58(np.arange(3.0), np.ones(4), name="frf", description="x")
    frf = make_frf()
    frf.voltage_frf = None
    with pytest.raises(ValueError, match="voltage_frf"):
        write_uff58(frf, ("voltage_frf",))


def test_csv_columns_and_values():
    frf = make_frf(n=9)
    text = write_csv(frf, ("frf", "if", "coherence"))
    header, *rows = text.strip().split("\n")
    assert header == "freq_hz,frf_re,frf_im,if_re,if_im,coherence"
    arr = np.array([[float(v) for v in r.split(",")] for r in rows])
    assert arr.shape == (9, 6)
    np.testing.assert_allclose(arr[:, 1] + 1j * arr[:, 2], frf.frf, rtol=1e-11)
    np.testing.assert_allclose(arr[:, 3] + 1j * arr[:, 4], frf.if_, rtol=1e-11)
    np.testing.assert_allclose(arr[:, 5], frf.coherence, rtol=1e-11)
