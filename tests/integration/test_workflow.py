"""The whole workflow over HTTP: spec -> identification -> approve -> run -> metrics and signals."""

import csv
import io
import math

import pytest

from conftest import random_spec


def rms(xs):
    return math.sqrt(sum(x * x for x in xs) / len(xs))


@pytest.fixture(scope="module")
def finished_run(lab):
    spec = lab.create_spec(random_spec(name="workflow", duration_s=2.0, peak=5.0, seed=3))
    run = lab.run(spec["id"])
    return spec, run


def test_run_completes_with_metrics(lab, finished_run):
    spec, run = finished_run
    assert run["status"] == "completed", run
    assert run["spec_id"] == spec["id"]
    table = lab.get("/api/v1/table").json()
    assert run["identification_id"] == table["approved_identification_id"] is not None
    assert table["state"] == "idle"
    m = run["metrics"]
    assert m["duration_s"] == pytest.approx(2.0, abs=1e-9)
    # FL+TVC with an identification of the same noise-free plant tracks a 5 m/s^2 reference
    # within a few percent (paper Section 4); 0.5 m/s^2 is the spec's acceptance.
    assert 0 < m["accel_error_rms_m_s2"] < 0.5
    assert m["acceptance_passed"] is True
    assert m["reference_peak_accel_m_s2"] == pytest.approx(5.0, rel=1e-6)
    assert 0 < m["peak_displacement_m"] < 0.14
    assert [b["band_hz"] for b in m["band_rms_error_m_s2"]][0] == [0.0, 1.0]
    # Per-band RMS errors are a Parseval split of the total over 0-200 Hz: their squares add up
    # to it less what lies above 200 Hz (0.4 % of the energy in this noise-free run since
    # Eq 19's F2 takes the reference velocity, issue 19; under 0.2 % before).
    total = math.sqrt(sum(b["rms_m_s2"] ** 2 for b in m["band_rms_error_m_s2"]))
    assert 0.99 * m["accel_error_rms_m_s2"] <= total <= m["accel_error_rms_m_s2"] * (1 + 1e-9)


def test_rms_error_equals_rms_of_archived_err(lab, finished_run):
    _, run = finished_run
    r = lab.get(f"/api/v1/runs/{run['id']}/signals", params={"names": "aref,a,err"})
    assert r.status_code == 200, r.text
    j = r.json()
    assert j["dt_s"] == pytest.approx(1e-4)
    assert j["names"] == ["aref", "a", "err"]
    n = round(run["metrics"]["duration_s"] / j["dt_s"])  # tracking samples
    err, a, aref = j["signals"]["err"], j["signals"]["a"], j["signals"]["aref"]
    assert len(err) >= n == 20000
    # Independent computation from the archived signal; JSON doubles round-trip exactly, so
    # only summation order differs.
    assert rms(err[:n]) == pytest.approx(run["metrics"]["accel_error_rms_m_s2"], rel=1e-9)
    # err is the difference of the two archived accelerations, aref - a (CONTRACT.md).
    assert max(abs(e - (y - x)) for e, x, y in zip(err, a, aref)) < 1e-9
    # and not a copy of either: the check above can tell the sign apart.
    assert max(abs(e + (y - x)) for e, x, y in zip(err, a, aref)) > 1e-3


def test_signals_decimate_names_and_csv(lab, finished_run):
    _, run = finished_run
    base = f"/api/v1/runs/{run['id']}/signals"
    full = lab.get(base, params={"names": "x,u"}).json()
    dec = lab.get(base, params={"names": "x,u", "decimate": 10}).json()
    assert set(dec["signals"]) == {"x", "u"}
    assert dec["dt_s"] == pytest.approx(1e-3)
    # Decimation keeps sample k*N, no filtering (CONTRACT.md).
    assert dec["signals"]["x"] == full["signals"]["x"][::10]
    assert dec["signals"]["u"] == full["signals"]["u"][::10]

    r = lab.get(base, params={"names": "a,x", "decimate": 100, "format": "csv"})
    assert r.status_code == 200
    assert r.headers["Content-Type"].startswith("text/csv")
    rows = list(csv.reader(io.StringIO(r.text)))
    assert rows[0] == ["t_s", "a", "x"]
    body = [[float(v) for v in row] for row in rows[1:] if row]
    assert len(body) == len(full["signals"]["x"][::100])
    assert body[1][0] == pytest.approx(0.01)
    # 17 significant digits: the CSV values equal the JSON doubles exactly.
    assert [row[2] for row in body] == full["signals"]["x"][::100]

    bad = lab.get(base, params={"names": "a,nope"})
    assert bad.status_code == 422 and bad.json()["errors"][0]["field"] == "query.names"


def test_same_spec_and_seed_gives_same_rms(lab, finished_run):
    spec, run = finished_run
    again = lab.run(spec["id"])
    assert again["status"] == "completed"
    assert again["id"] != run["id"]
    assert again["metrics"]["accel_error_rms_m_s2"] == run["metrics"]["accel_error_rms_m_s2"]
    # A different reference seed is a different test, with a different figure: the equality
    # above is not a constant.
    other = lab.create_spec(random_spec(name="workflow-seed4", duration_s=2.0, peak=5.0, seed=4))
    o = lab.run(other["id"])
    assert o["metrics"]["accel_error_rms_m_s2"] != run["metrics"]["accel_error_rms_m_s2"]


def test_listings_and_frf(lab, finished_run):
    spec, run = finished_run
    runs = lab.get("/api/v1/runs", params={"spec_id": spec["id"]}).json()
    assert run["id"] in [x["id"] for x in runs["items"]]
    assert all(x["spec_id"] == spec["id"] for x in runs["items"])
    specs = lab.get("/api/v1/specs", params={"limit": 1, "offset": 0}).json()
    assert len(specs["items"]) == 1 and specs["total"] >= 1 and specs["limit"] == 1
    ident_id = run["identification_id"]
    ident = lab.get(f"/api/v1/identifications/{ident_id}").json()
    assert ident["approved"] is True and ident["approvals"][0]["superseded_at"] is None
    # The noise-free identification recovers the paper's Table 1 hydraulic parameters.
    assert ident["hydraulic_parameters"]["area_m2"] == pytest.approx(5.9e-3, rel=1e-3)
    assert ident["hydraulic_parameters"]["bulk_modulus_pa"] == pytest.approx(1.5e9, rel=1e-3)
    frf = lab.get(f"/api/v1/identifications/{ident_id}/frf", params={"decimate": 4}).json()
    n = len(frf["freq_hz"])
    assert n > 10
    for k in ("af", "frf", "if"):
        assert len(frf[k]["re"]) == len(frf[k]["im"]) == n
    assert len(frf["coherence"]) == n
    assert all(0.0 <= c <= 1.0 + 1e-12 for c in frf["coherence"])
