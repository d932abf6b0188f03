#pragma once
/// @file Parser of PEER NGA strong-motion `.AT2` files (acceleration in g). Both header forms:
/// the older numbers line "1560    0.0200    NPTS, DT" and the newer "NPTS=  1991, DT=   .0100
/// SEC". Pure text in, samples out: no file I/O. Not real-time code.
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace shakelab::api {

inline constexpr double kStandardGravity_m_s2 = 9.80665;

/// A parsed record. Acceleration already converted from g to m/s^2.
struct At2Record {
  std::string title;  ///< line 2 of the header (event, date, station, component)
  std::size_t npts = 0;
  double dt_s = 0.0;
  std::vector<double> accel_m_s2;
  enum class HeaderForm {
    kOlderNumbersFirst,
    kNewerKeyValue
  } header_form = HeaderForm::kNewerKeyValue;
};

/// Thrown for a malformed file; `line()` is 1-based (0 when the problem is not tied to a line).
/// The message starts with "line N: ".
class At2Error : public std::invalid_argument {
 public:
  At2Error(std::size_t line, const std::string& message);
  [[nodiscard]] std::size_t line() const noexcept { return line_; }

 private:
  std::size_t line_;
};

/// Parses the text of an .AT2 file. Checks: a units line saying G, an NPTS/DT line of either
/// form with NPTS >= 1 and DT > 0, exactly NPTS finite values after it. Throws At2Error.
[[nodiscard]] At2Record parse_at2(std::string_view text);

}  // namespace shakelab::api
