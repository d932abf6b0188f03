#include "api/at2.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <regex>

#include "api/utf8.hpp"

namespace shakelab::api {
namespace {

std::vector<std::string_view> split_lines(std::string_view text) {
  std::vector<std::string_view> lines;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    if (end == text.size()) break;
    start = end + 1;
  }
  // A trailing newline leaves one empty line that is not part of the file.
  while (!lines.empty() && lines.back().find_first_not_of(" \t") == std::string_view::npos) {
    lines.pop_back();
  }
  return lines;
}

std::string upper(std::string_view s) {
  std::string u(s);
  std::transform(u.begin(), u.end(), u.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return u;
}

}  // namespace

At2Error::At2Error(std::size_t line, const std::string& message)
    : std::invalid_argument(line > 0 ? "line " + std::to_string(line) + ": " + message : message),
      line_(line) {}

At2Record parse_at2(std::string_view text) {
  const auto lines = split_lines(text);
  if (lines.size() < 4) {
    throw At2Error(lines.size() + 1,
                   "an .AT2 file has a 4-line header (title, event, units, NPTS/DT); the text "
                   "ends after " +
                       std::to_string(lines.size()) + " lines");
  }
  At2Record rec;
  rec.title = std::string(lines[1]);
  const std::string units = upper(lines[2]);
  if (units.find("ACCELERATION") == std::string::npos ||
      units.find("UNITS OF G") == std::string::npos) {
    throw At2Error(3, "expected 'ACCELERATION TIME SERIES IN UNITS OF G', got '" +
                          printable(lines[2], 80) + "'");
  }

  // Header line 4, either form. Numbers like ".0100" have no leading digit.
  static const std::regex kNewer(
      R"(^\s*NPTS\s*=\s*([0-9]+)\s*,\s*DT\s*=\s*([0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)\s*(SEC|S)?\b.*$)",
      std::regex::icase);
  static const std::regex kOlder(
      R"(^\s*([0-9]+)\s+([0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)\s+NPTS\s*,\s*DT.*$)",
      std::regex::icase);
  const std::string header(lines[3]);
  // std::regex matches recursively, one frame per character: a megabyte-long line would
  // overflow the stack. A real header line is under 80 characters.
  if (header.size() > 256) {
    throw At2Error(4,
                   "the NPTS/DT line is " + std::to_string(header.size()) +
                       " characters long; expected 'NPTS=  N, DT=  dt SEC' or 'N  dt  NPTS, DT'");
  }
  std::smatch m;
  if (std::regex_match(header, m, kNewer)) {
    rec.header_form = At2Record::HeaderForm::kNewerKeyValue;
  } else if (std::regex_match(header, m, kOlder)) {
    rec.header_form = At2Record::HeaderForm::kOlderNumbersFirst;
  } else {
    throw At2Error(4, "expected 'NPTS=  N, DT=  dt SEC' or 'N  dt  NPTS, DT', got '" +
                          printable(header, 80) + "'");
  }
  const unsigned long long npts = std::strtoull(m[1].str().c_str(), nullptr, 10);
  rec.dt_s = std::strtod(m[2].str().c_str(), nullptr);
  if (npts < 1 || npts > 100'000'000ULL) {
    throw At2Error(4, "NPTS = " + m[1].str() + " must be at least 1");
  }
  if (!(rec.dt_s > 0.0) || !std::isfinite(rec.dt_s)) {
    throw At2Error(4, "DT = " + m[2].str() + " s must be > 0");
  }
  rec.npts = static_cast<std::size_t>(npts);
  // Every value takes at least two bytes ("0 "): NPTS beyond that cannot be in the text, and
  // reserving it would let a 100-byte file claim 800 MB.
  if (rec.npts > text.size() / 2 + 1) {
    throw At2Error(4, "NPTS = " + m[1].str() + " is more values than the text can hold");
  }
  rec.accel_m_s2.reserve(rec.npts);

  for (std::size_t li = 4; li < lines.size(); ++li) {
    const std::string line(lines[li]);
    const char* p = line.c_str();
    const char* end = p + line.size();
    while (true) {
      while (p < end && std::isspace(static_cast<unsigned char>(*p))) ++p;
      if (p >= end) break;
      // strtod stops where the next Fortran field starts, so values that touch
      // ("1.0E-03-2.0E-03") are split correctly.
      char* stop = nullptr;
      errno = 0;
      const double g = std::strtod(p, &stop);
      if (stop == p) {
        std::string tok(p, std::find_if(p, end, [](char c) {
                          return std::isspace(static_cast<unsigned char>(c));
                        }));
        throw At2Error(li + 1, "'" + printable(tok, 40) + "' is not a number");
      }
      if (!std::isfinite(g) || errno == ERANGE) {
        throw At2Error(li + 1, "value '" + printable(std::string_view(p, stop - p), 40) +
                                   "' is not a finite number");
      }
      if (rec.accel_m_s2.size() == rec.npts) {
        throw At2Error(li + 1, "more values than NPTS = " + std::to_string(rec.npts));
      }
      rec.accel_m_s2.push_back(g * kStandardGravity_m_s2);
      p = stop;
    }
  }
  if (rec.accel_m_s2.size() != rec.npts) {
    throw At2Error(lines.size(), "the file ends after " + std::to_string(rec.accel_m_s2.size()) +
                                     " of NPTS = " + std::to_string(rec.npts) + " values");
  }
  return rec;
}

}  // namespace shakelab::api
