"""The netCDF-4 writer's file, read back with netCDF4-python and xarray: dimensions, values bit
for bit, units and attributes. Runs the C++ fixture given in NETCDF_FIXTURE."""
import math
import os
import struct
import subprocess
import tempfile

import netCDF4
import numpy as np
import xarray as xr


def write_fixture(path):
    subprocess.run([os.environ["NETCDF_FIXTURE"], path], check=True)


def test_netcdf4_python_reads_dimensions_values_units_attributes():
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "x.nc")
        write_fixture(path)
        with netCDF4.Dataset(path) as nc:
            assert nc.data_model == "NETCDF4"
            assert len(nc.dimensions["time"]) == 20000
            assert len(nc.dimensions["frequency"]) == 3
            assert nc.variables["a"].dimensions == ("time",)
            assert nc.variables["a"].units == "m/s^2"
            assert nc.variables["time"].units == "s"
            assert nc.variables["frf_real"].units == "(m/s^2)/(N/s)"
            a = nc.variables["a"][:].filled()
            # math.sin is the C library's, as in the writer (numpy's may differ in the last ulp).
            expected = np.array([math.sin(0.001 * i) * 1e-3 for i in range(20000)])
            expected[1] = -0.0
            expected[2] = 5e-324
            # Bit for bit: compare the IEEE-754 patterns (-0.0 and the subnormal included).
            assert a.dtype == np.float64
            assert (a.view(np.uint64) == expected.view(np.uint64)).all()
            assert nc.variables["time"][1] == 1e-4
            assert nc.table_name == "east"
            assert nc.run_id == 42 and isinstance(nc.run_id, (int, np.integer))
            assert nc.level_db == -6.0
            assert nc.title == "ShakeLab run 42 \u00b5"
            assert nc.variables["none"].shape == (0,)


def test_xarray_opens_it_with_time_as_coordinate():
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "x.nc")
        write_fixture(path)
        with xr.open_dataset(path) as ds:
            assert "time" in ds.coords
            assert ds["a"].attrs["units"] == "m/s^2"
            assert float(ds["a"].sel(time=1e-4 * 1000, method="nearest")) == \
                math.sin(1.0) * 1e-3
            assert ds.attrs["table_name"] == "east"
