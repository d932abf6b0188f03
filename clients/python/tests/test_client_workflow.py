"""The Python client against the real server: spec -> identification -> approve -> run ->
metrics and signals as numpy arrays."""

import numpy as np
import pytest

from shakelab import Frf, Identification, Run, Signals, Spec

from conftest import SHORT_SPEC


def test_health_needs_no_token(server):
    from shakelab import Client

    h = Client(server.url, token=None, timeout_s=5).health()
    assert h["status"] == "ok" and h["plant"] == "simulated"


def test_whoami_of_the_engineer_token(client):
    w = client.whoami()
    assert w["role"] == "engineer"


def test_spec_create_show_list(client):
    s = client.create_spec(dict(SHORT_SPEC, name="pytest-spec-crud"))
    assert isinstance(s, Spec) and s.id > 0 and s["name"] == "pytest-spec-crud"
    assert s["reference_summary"]["duration_s"] == pytest.approx(2.0)
    assert s["reference_summary"]["peak_accel_m_s2"] == pytest.approx(10.0, rel=1e-6)
    again = client.get_spec(s.id)
    assert again["spec"]["acceptance"]["accel_error_rms_m_s2"] == pytest.approx(0.5)
    ids = [x.id for x in client.iter_specs(page_size=1)]  # pagination followed to the end
    assert s.id in ids and len(ids) == len(set(ids)) == client.list_specs()["total"]


def test_identification_wait_reports_progress(server, approved_ident):
    c = server.client()
    ident = c.get_identification(approved_ident.id)
    assert isinstance(ident, Identification) and ident.status == "completed" and ident["approved"]
    assert ident["approvals"] and ident["approvals"][-1]["approved_by"]
    assert c.table()["approved_identification_id"] == ident.id
    frf = c.identification_frf(ident.id)
    assert isinstance(frf, Frf)
    n = len(frf.freq_hz)
    assert n > 10 and all(len(getattr(frf, k)) == n for k in ("af", "frf", "if_", "coherence"))
    assert np.iscomplexobj(frf.frf) and np.all(np.diff(frf.freq_hz) > 0)
    assert np.all((frf.coherence >= -1e-9) & (frf.coherence <= 1 + 1e-9))
    # FRF = AF/(j w), IF = 1/FRF (model.md, Section 3.2) where both are defined
    q = ident["quality"]["band_hz"]
    sel = (frf.freq_hz >= q[0]) & (frf.freq_hz <= q[1]) & (frf.freq_hz > 0)
    np.testing.assert_allclose(frf.frf[sel], frf.af[sel] / (2j * np.pi * frf.freq_hz[sel]), rtol=1e-6)
    np.testing.assert_allclose(frf.if_[sel] * frf.frf[sel], 1.0, rtol=1e-6)


def test_wait_progress_callback_sees_a_whole_run(server, approved_ident, short_spec):
    c = server.client()
    seen = []
    run = c.start_run(short_spec.id, simulation={"noise": False, "seed": 1})
    assert isinstance(run, Run) and run.status in ("queued", "running")
    final = c.wait(run, 300, progress=lambda j, f: seen.append((j.status, f)), poll_s=0.02)
    assert final.status == "completed", final
    assert seen[-1] == ("completed", 1.0)
    fracs = [f for _, f in seen if f is not None]
    # the callback's fraction never goes back (the run resource's own progress may drop to 0
    # while the server archives a finished fast run; the client holds the highest value)
    assert fracs == sorted(fracs)


def test_wait_times_out_with_the_last_state(server, approved_ident, short_spec):
    from shakelab import WaitTimeout

    c = server.client()
    run = c.start_run(short_spec.id, pace="realtime")  # 2 s of wall clock
    with pytest.raises(WaitTimeout) as e:
        c.wait(run, timeout_s=0.3)
    assert isinstance(e.value, TimeoutError)
    assert e.value.last.id == run.id and e.value.last.status in ("queued", "running")
    assert c.wait(run, 120).status == "completed"


def test_run_metrics_and_signals_agree(server, approved_ident, completed_run):
    c = server.client()
    run = c.get_run(completed_run.id)
    m = run["metrics"]
    assert run["identification_id"] == approved_ident.id  # the approved one by default
    sig = c.run_signals(run.id)
    assert isinstance(sig, Signals)
    assert sig.dt_s == pytest.approx(1e-4)
    for name in ("aref", "a", "err", "x", "dp", "ysp", "u"):
        assert sig[name].dtype == np.float64 and len(sig[name]) == sig.samples
    assert sig.samples * sig.dt_s >= 2.0 - 1e-9  # the whole 2 s reference (plus fades if any)
    np.testing.assert_allclose(sig["err"], sig["aref"] - sig["a"], atol=1e-9)  # CONTRACT.md: err = aref - a
    # the archived error gives the reported RMS
    assert np.sqrt(np.mean(sig["err"] ** 2)) == pytest.approx(m["accel_error_rms_m_s2"], rel=0.02)
    assert np.max(np.abs(sig["x"])) == pytest.approx(m["peak_displacement_m"], rel=0.02)
    assert m["acceptance_passed"] == (m["accel_error_rms_m_s2"] <= 0.5)


def test_decimated_signals_and_csv_match_full_rate(server, completed_run):
    c = server.client()
    full = c.run_signals(completed_run.id, ["a", "x"])
    dec = c.run_signals(completed_run.id, ["a", "x"], decimate=10)
    assert dec.dt_s == pytest.approx(10 * full.dt_s)
    assert len(dec["a"]) == pytest.approx(full.samples / 10, abs=1)
    text = c.run_signals_csv(completed_run.id, ["a", "x"], decimate=10)
    header, *rows = text.strip().splitlines()
    assert header.split(",") == ["t_s", "a", "x"]
    arr = np.array([[float(v) for v in r.split(",")] for r in rows])
    np.testing.assert_allclose(arr[:, 1], dec["a"], rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(arr[:, 0], np.arange(len(arr)) * dec.dt_s, atol=1e-9)


def test_list_runs_filtered_by_spec(server, completed_run, short_spec):
    c = server.client()
    runs = list(c.iter_runs(spec_id=short_spec.id))
    assert completed_run.id in [r.id for r in runs]
    assert all(r["spec_id"] == short_spec.id for r in runs)
