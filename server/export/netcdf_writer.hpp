#pragma once
/// @file
/// A small netCDF-4 writer (Debian's libnetcdf) from plain arrays and attributes: named
/// dimensions, float64 variables over them (shuffle + deflate, lossless), attributes (text,
/// float64, int64) on variables and on the file. The file is built in memory and returned as
/// bytes, ready for an HTTP body. Knows nothing of runs or identifications (run_export.hpp does).
/// Not RT-safe.

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace shakelab::exporting {

using AttributeValue = std::variant<std::string, double, std::int64_t>;

struct Attribute {
  std::string name;
  AttributeValue value;
};

/// A float64 variable over `dimensions` (row-major data, size = product of their lengths).
struct Variable {
  std::string name;
  std::vector<std::string> dimensions;
  std::vector<double> data;
  std::vector<Attribute> attributes;  ///< e.g. units, long_name
};

struct Dimension {
  std::string name;
  std::size_t length = 0;
};

struct Dataset {
  std::vector<Dimension> dimensions;
  std::vector<Variable> variables;
  std::vector<Attribute> attributes;  ///< global attributes
};

/// The netCDF-4 file of `dataset`. std::invalid_argument when a variable names an unknown
/// dimension or its data does not fit its shape, or a name is empty or used twice;
/// std::runtime_error with libnetcdf's message when the library fails.
std::vector<std::byte> to_netcdf4(const Dataset& dataset);

}  // namespace shakelab::exporting
