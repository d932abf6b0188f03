"""The archive's routes on one server (SQLite): table names on every record, listings per
table, DELETE of a run's signals (metrics and audit kept), netCDF-4 exports of a run and an
identification read back with netCDF4-python and xarray (values equal to the signals API,
units, test conditions), the Python client's and CLI's export, and the archive in /metrics."""

import subprocess
import sys

import netCDF4
import numpy as np
import xarray as xr

from conftest import REPO, assert_problem, binary, random_spec

sys.path.insert(0, str(REPO / "clients" / "python"))
from shakelab.client import Client  # noqa: E402


def finished_run(lab, name):
    spec = lab.create_spec(random_spec(name=name))
    run = lab.run(spec["id"])
    assert run["status"] == "completed", run
    return spec, run


def test_records_name_their_table_and_listings_filter_by_it(lab):
    spec, run = finished_run(lab, "table-names")
    assert lab.get("/api/v1/table").json()["table_name"] == "table-1"
    assert run["table_name"] == "table-1" and spec["table_name"] == "table-1"
    ident = lab.get("/api/v1/identifications").json()["items"][0]
    assert ident["table_name"] == "table-1"
    for path in ("/api/v1/runs", "/api/v1/specs", "/api/v1/identifications"):
        own = lab.get(path).json()
        assert own["total"] == lab.get(path + "?table=*").json()["total"] == \
            lab.get(path + "?table=table-1").json()["total"]
        assert lab.get(path + "?table=elsewhere").json()["total"] == 0
        assert_problem(lab.get(path + "?table=no%2Fslash"), 400, "bad-request")


def test_netcdf_export_of_a_run_matches_the_signals(lab, tmp_path):
    spec, run = finished_run(lab, "export")
    r = lab.get(f"/api/v1/runs/{run['id']}/export?format=netcdf", role="viewer")
    assert r.status_code == 200, r.text
    assert r.headers["Content-Type"] == "application/x-netcdf"
    path = tmp_path / "run.nc"
    path.write_bytes(r.content)
    sig = lab.get(f"/api/v1/runs/{run['id']}/signals?names=aref,a,err,x,u&format=json").json()
    with netCDF4.Dataset(path) as nc:
        assert nc.data_model == "NETCDF4"
        assert nc.table_name == "table-1"
        assert nc.run_id == run["id"] and nc.spec_id == spec["id"]
        assert nc.spec_name == "export" and nc.controller_kind == "fl_tvc"
        assert nc.status == "completed" and nc.level_db == 0.0
        assert nc.metric_accel_error_rms_m_s2 == run["metrics"]["accel_error_rms_m_s2"]
        assert nc.variables["a"].units == "m/s^2"
        assert nc.variables["x"].units == "m"
        assert nc.variables["u"].units == "V"
        assert nc.variables["time"].units == "s"
        n = len(nc.dimensions["time"])
        assert n == len(sig["signals"]["a"])
        for name in ("aref", "a", "err", "x", "u"):
            assert np.array_equal(nc.variables[name][:].filled(), np.array(sig["signals"][name])), name
    with xr.open_dataset(path) as ds:
        assert ds["a"].dims == ("time",)
        assert float(ds["time"][-1]) == (n - 1) * float(ds["time"][1])
    assert_problem(lab.get(f"/api/v1/runs/{run['id']}/export?format=hdf4"), 422, "validation",
                   "query.format")
    assert_problem(lab.get("/api/v1/runs/999999/export"), 404, "not-found")


def test_netcdf_export_of_an_identification(lab, tmp_path):
    ident = lab.get("/api/v1/identifications").json()["items"][0]
    r = lab.get(f"/api/v1/identifications/{ident['id']}/export", role="viewer")
    assert r.status_code == 200, r.text
    (tmp_path / "i.nc").write_bytes(r.content)
    frf = lab.get(f"/api/v1/identifications/{ident['id']}/frf").json()
    with netCDF4.Dataset(tmp_path / "i.nc") as nc:
        assert nc.identification_id == ident["id"] and nc.approved == 1
        assert nc.variables["frequency"].units == "Hz"
        assert nc.variables["frf_real"].units == "(m/s^2)/(N/s)"
        assert nc.variables["frf_real"].dimensions == ("frequency",)
        f = nc.variables["frequency"][:].filled()
        assert np.allclose(f, np.array(frf["freq_hz"]), rtol=0, atol=0)
        assert nc.hydraulics_area_m2 > 0


def test_client_and_cli_export(lab, tmp_path):
    _, run = finished_run(lab, "client-export")
    c = Client(lab.url(""), lab.token("viewer"))
    data = c.export_run(run["id"])
    assert data[:4] == b"\x89HDF"  # netCDF-4 is HDF5
    out = tmp_path / "cli.nc"
    subprocess.run(["sh", str(REPO / "clients" / "python" / "shakelabctl"), "--url", lab.url(""),
                    "--token", lab.token("viewer"), "export", "run", str(run["id"]),
                    "--out", str(out)], check=True, capture_output=True)
    with netCDF4.Dataset(out) as nc:
        assert nc.run_id == run["id"]


def test_delete_removes_signals_keeps_metrics_and_audit(lab):
    _, run = finished_run(lab, "retention")
    before = lab.get("/metrics").text
    assert "shakelab_archive_size_bytes " in before
    stored = [line for line in before.splitlines()
              if line.startswith("shakelab_archive_signal_stored_bytes ")]
    assert stored and int(stored[0].split()[1]) > 0
    assert lab.delete(f"/api/v1/runs/{run['id']}", role="operator").status_code == 403
    r = lab.delete(f"/api/v1/runs/{run['id']}", role="engineer")
    assert r.status_code == 204, r.text
    after = lab.get(f"/api/v1/runs/{run['id']}").json()
    assert after["status"] == "completed" and after["metrics"] == run["metrics"]
    assert after["signals_deleted_at"]
    assert_problem(lab.get(f"/api/v1/runs/{run['id']}/signals?names=a"), 410, "gone")
    # The netCDF export still carries the conditions and metrics, without signals.
    r = lab.get(f"/api/v1/runs/{run['id']}/export")
    assert r.status_code == 200
    audit = lab.db().execute("SELECT action, target, outcome, actor FROM audit_log "
                             "WHERE action = 'DELETE /api/v1/runs/{id}' ORDER BY id").fetchall()
    assert (f"/api/v1/runs/{run['id']}", 403) in [(a[1], a[2]) for a in audit]
    assert (f"/api/v1/runs/{run['id']}", 204) in [(a[1], a[2]) for a in audit]
    assert lab.delete(f"/api/v1/runs/{run['id']}").status_code == 204  # already gone: same
    assert_problem(lab.delete("/api/v1/runs/999999"), 404, "not-found")
    # The audit entries say who deleted and what was freed, and that the second freed nothing.
    freed = lab.db().execute("SELECT actor, role, detail FROM audit_log WHERE action = "
                             "'DELETE /api/v1/runs/{id}' AND outcome = 204 AND target = ? "
                             "ORDER BY id", (f"/api/v1/runs/{run['id']}",)).fetchall()
    assert len(freed) == 2, freed
    assert freed[0][1] == "engineer" and freed[0][0]
    assert freed[0][2].startswith(f"signals of run {run['id']} deleted: 7 signals, "), freed[0]
    assert "bytes raw) freed" in freed[0][2]
    assert "already deleted at " + after["signals_deleted_at"] in freed[1][2], freed[1]
    assert freed[1][2].endswith("nothing freed")


def test_tables_of_the_archive(lab):
    t = lab.get("/api/v1/tables", role="viewer").json()
    assert t["this_table"] == "table-1"
    assert [i["name"] for i in t["items"]] == ["table-1"]
    mine = t["items"][0]
    assert mine["this_server"] is True
    assert mine["runs"] == lab.get("/api/v1/runs").json()["total"]
    assert mine["specs"] == lab.get("/api/v1/specs").json()["total"]
    assert lab.get("/api/v1/tables", role=None).status_code == 401


def test_prune_audits_who_and_what_and_check_passes(make_server):
    lab = make_server()  # its own archive: prune takes every finished run of the table
    lab.identify()
    _, run = finished_run(lab, "prune")
    db = f"sqlite://{lab.data_dir / 'shakelab.db'}"
    out = subprocess.run([str(binary()), "archive", "prune", "--older-than", "0", "--archive", db],
                         check=True, capture_output=True, text=True)
    assert "pruned the signals of" in out.stdout
    row = lab.db().execute("SELECT actor, target, detail FROM audit_log WHERE action = "
                           "'archive prune' ORDER BY id DESC LIMIT 1").fetchone()
    assert row[0].startswith("cli:"), row
    pruned = set()
    for part in row[1].removeprefix("runs ").split(","):
        a, _, b = part.partition("-")
        pruned.update(range(int(a), int(b or a) + 1))
    assert run["id"] in pruned, row
    assert "bytes raw) freed" in row[2] and "signals of " in row[2]
    assert lab.get(f"/api/v1/runs/{run['id']}").json()["signals_deleted_at"]
    check = subprocess.run([str(binary()), "archive", "check", "--full", "--archive", db],
                           capture_output=True, text=True)
    assert check.returncode == 0 and check.stdout.strip().endswith(
        "ok (every signal and spectrum decoded)"), check.stdout + check.stderr


def test_prune_keep_approved_keeps_the_runs_of_the_approved_identification(make_server):
    lab = make_server()
    lab.identify()
    _, old = finished_run(lab, "made-with-the-first")
    current = lab.identify()  # approved: the first identification is superseded
    _, kept = finished_run(lab, "made-with-the-second")
    assert kept["identification_id"] == current["id"] != old["identification_id"]
    db = f"sqlite://{lab.data_dir / 'shakelab.db'}"
    out = subprocess.run([str(binary()), "archive", "prune", "--older-than", "0",
                          "--keep-approved", "--archive", db],
                         check=True, capture_output=True, text=True)
    assert "runs of the approved identification kept" in out.stdout, out.stdout
    assert lab.get(f"/api/v1/runs/{old['id']}").json()["signals_deleted_at"]
    assert lab.get(f"/api/v1/runs/{old['id']}/signals?names=a").status_code == 410
    assert lab.get(f"/api/v1/runs/{kept['id']}").json()["signals_deleted_at"] is None
    a = lab.get(f"/api/v1/runs/{kept['id']}/signals?names=a&format=json")
    assert a.status_code == 200 and len(a.json()["signals"]["a"]) > 0, a.text[:200]
