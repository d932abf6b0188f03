// Writes a known dataset with server/export/netcdf_writer to the path given, for
// test_netcdf_writer.py to read back with netCDF4-python and xarray.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include "server/export/netcdf_writer.hpp"

int main(int argc, char** argv) {
  using namespace shakelab::exporting;
  if (argc != 2) {
    std::fprintf(stderr, "usage: netcdf_fixture OUT.nc\n");
    return 2;
  }
  Dataset ds;
  const std::size_t n = 20000;
  ds.dimensions = {{"time", n}, {"frequency", 3}, {"empty", 0}};
  Variable t{
      "time", {"time"}, {}, {{"units", std::string("s")}, {"long_name", std::string("time")}}};
  Variable a{"a", {"time"}, {}, {{"units", std::string("m/s^2")}}};
  for (std::size_t i = 0; i < n; ++i) {
    t.data.push_back(1e-4 * static_cast<double>(i));
    a.data.push_back(std::sin(0.001 * static_cast<double>(i)) * 1e-3);
  }
  a.data[1] = -0.0;
  a.data[2] = std::numeric_limits<double>::denorm_min();
  ds.variables = {
      t,
      a,
      {"frf_real", {"frequency"}, {1.0, 0.5, -2.0}, {{"units", std::string("(m/s^2)/(N/s)")}}},
      {"none", {"empty"}, {}, {}}};
  ds.attributes = {{"table_name", std::string("east")},
                   {"run_id", std::int64_t{42}},
                   {"level_db", -6.0},
                   {"title", std::string("ShakeLab run 42 \xc2\xb5")}};
  const auto bytes = to_netcdf4(ds);
  std::ofstream(argv[1], std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  // Refusals: a shape that does not fit, an unknown dimension.
  Dataset bad = ds;
  bad.variables[0].data.pop_back();
  try {
    to_netcdf4(bad);
    return 3;
  } catch (const std::invalid_argument&) {
  }
  bad = ds;
  bad.variables[0].dimensions = {"nope"};
  try {
    to_netcdf4(bad);
    return 4;
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
