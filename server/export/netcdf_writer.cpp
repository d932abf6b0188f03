#include "server/export/netcdf_writer.hpp"

#include <netcdf.h>
#include <netcdf_mem.h>

#include <cstdlib>
#include <map>
#include <set>
#include <stdexcept>

namespace shakelab::exporting {

namespace {

void check(int rc, const std::string& what) {
  if (rc != NC_NOERR) throw std::runtime_error("netCDF: " + what + ": " + nc_strerror(rc));
}

void put_attribute(int ncid, int varid, const Attribute& a) {
  if (a.name.empty()) throw std::invalid_argument("netCDF attribute with an empty name");
  if (const auto* s = std::get_if<std::string>(&a.value)) {
    check(nc_put_att_text(ncid, varid, a.name.c_str(), s->size(), s->data()), a.name);
  } else if (const auto* d = std::get_if<double>(&a.value)) {
    check(nc_put_att_double(ncid, varid, a.name.c_str(), NC_DOUBLE, 1, d), a.name);
  } else {
    const long long v = std::get<std::int64_t>(a.value);
    check(nc_put_att_longlong(ncid, varid, a.name.c_str(), NC_INT64, 1, &v), a.name);
  }
}

// Closes (and so frees) the in-memory file if writing fails half-way.
struct OpenFile {
  int ncid = -1;
  ~OpenFile() {
    if (ncid >= 0) {
      NC_memio memio{};
      if (nc_close_memio(ncid, &memio) == NC_NOERR) std::free(memio.memory);
    }
  }
};

}  // namespace

std::vector<std::byte> to_netcdf4(const Dataset& ds) {
  std::map<std::string, std::size_t> lengths;
  for (const auto& d : ds.dimensions) {
    if (d.name.empty() || !lengths.emplace(d.name, d.length).second) {
      throw std::invalid_argument("netCDF dimension name '" + d.name + "' is empty or repeated");
    }
  }
  std::set<std::string> names;
  for (const auto& v : ds.variables) {
    if (v.name.empty() || !names.insert(v.name).second) {
      throw std::invalid_argument("netCDF variable name '" + v.name + "' is empty or repeated");
    }
    std::size_t size = 1;
    for (const auto& d : v.dimensions) {
      const auto it = lengths.find(d);
      if (it == lengths.end()) {
        throw std::invalid_argument("netCDF variable '" + v.name + "' uses unknown dimension '" +
                                    d + "'");
      }
      size *= it->second;
    }
    if (size != v.data.size()) {
      throw std::invalid_argument("netCDF variable '" + v.name + "' has " +
                                  std::to_string(v.data.size()) + " values for a shape of " +
                                  std::to_string(size));
    }
  }

  OpenFile file;
  check(nc_create_mem("shakelab.nc", NC_NETCDF4 | NC_CLOBBER, 1 << 20, &file.ncid), "create");
  const int ncid = file.ncid;
  std::map<std::string, int> dimids;
  for (const auto& d : ds.dimensions) {
    int id = 0;
    check(nc_def_dim(ncid, d.name.c_str(), d.length, &id), "dimension " + d.name);
    dimids[d.name] = id;
  }
  std::vector<int> varids;
  for (const auto& v : ds.variables) {
    std::vector<int> dims;
    for (const auto& d : v.dimensions) dims.push_back(dimids.at(d));
    int id = 0;
    check(nc_def_var(ncid, v.name.c_str(), NC_DOUBLE, static_cast<int>(dims.size()), dims.data(),
                     &id),
          "variable " + v.name);
    // Shuffle + deflate level 1: lossless, most of the gain, little time (HDF5 filters every
    // netCDF-4 reader has).
    if (!dims.empty() && !v.data.empty()) {
      check(nc_def_var_deflate(ncid, id, 1, 1, 1), "deflate " + v.name);
    }
    for (const auto& a : v.attributes) put_attribute(ncid, id, a);
    varids.push_back(id);
  }
  for (const auto& a : ds.attributes) put_attribute(ncid, NC_GLOBAL, a);
  check(nc_enddef(ncid), "enddef");
  for (std::size_t i = 0; i < ds.variables.size(); ++i) {
    if (!ds.variables[i].data.empty()) {
      check(nc_put_var_double(ncid, varids[i], ds.variables[i].data.data()),
            "data of " + ds.variables[i].name);
    }
  }
  NC_memio memio{};
  const int rc = nc_close_memio(ncid, &memio);
  file.ncid = -1;
  check(rc, "close");
  const auto* bytes = static_cast<const std::byte*>(memio.memory);
  std::vector<std::byte> out(bytes, bytes + memio.size);
  std::free(memio.memory);
  return out;
}

}  // namespace shakelab::exporting
