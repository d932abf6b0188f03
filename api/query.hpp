#pragma once
/// @file The one strict parser of URL query strings and path ids. Every route reads its query
/// parameters through Query, so the rules hold everywhere: integers are ASCII digits only and
/// in range, a parameter may be given once, unknown parameters are refused, and every value is
/// valid UTF-8 without control characters. Errors are ApiError 422 naming `query.<name>`
/// (CONTRACT.md); a bad path id is 404. Not real-time code.
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace shakelab::api {

/// A parsed query string: (name, value) pairs in the order given, percent-decoded.
class Query {
 public:
  Query() = default;

  /// Parses the part of a request target after '?' ("" = no parameters). '+' is a space, a
  /// %-escape needs two hex digits, and the decoded names and values must be valid UTF-8 with
  /// no control characters: else 422 naming query.<name> ("query" when the name itself is
  /// bad). Empty segments ("a=1&&b=2") are ignored.
  [[nodiscard]] static Query parse(std::string_view raw);

  /// 422 query.<name> for the first parameter whose name is not in `allowed`.
  void allow_only(const std::vector<std::string>& allowed) const;

  /// True when the parameter is present (any number of times).
  [[nodiscard]] bool has(std::string_view name) const;
  /// The value of a single-valued parameter, nullopt when absent; 422 when it is given more
  /// than once or is empty ("?limit=").
  [[nodiscard]] std::optional<std::string> get(std::string_view name) const;

  /// An integer in [lo, hi] written with ASCII digits only (no sign, blank, '+', fraction,
  /// exponent or hex); 422 otherwise, naming the range.
  [[nodiscard]] std::optional<std::int64_t> integer(std::string_view name, std::int64_t lo,
                                                    std::int64_t hi) const;
  /// A decimal number ("500", "12.5"; no sign, exponent, inf or nan) with lo < value <= hi.
  [[nodiscard]] std::optional<double> number(std::string_view name, double lo, double hi) const;
  /// One of `choices` (exact, case-sensitive).
  [[nodiscard]] std::optional<std::string> one_of(
      std::string_view name, std::initializer_list<std::string_view> choices) const;
  /// A comma-separated list whose elements are all in `choices`, each at most once: an
  /// unknown, empty or repeated element is 422.
  [[nodiscard]] std::optional<std::vector<std::string>> list_of(
      std::string_view name, const std::vector<std::string>& choices) const;

  [[nodiscard]] const std::vector<std::pair<std::string, std::string>>& items() const {
    return items_;
  }

 private:
  std::vector<std::pair<std::string, std::string>> items_;
};

/// A strictly positive integer of ASCII digits, or nullopt (sign, blank, overflow, ...).
[[nodiscard]] std::optional<std::int64_t> parse_positive_digits(std::string_view text) noexcept;

/// A positive integer path id ("/api/v1/runs/{id}"): 404 for anything else (not a number,
/// <= 0, overflow, a sign or blank), naming the resource.
[[nodiscard]] std::int64_t parse_id(std::string_view text, std::string_view resource);

struct Pagination {
  int limit = 50;
  std::int64_t offset = 0;
};
/// Query parameters limit (1..500, default 50) and offset (0..2^53, default 0).
[[nodiscard]] Pagination parse_pagination(const Query& query);

/// Names of the archived run signals, in archive order (t is computed, never stored).
[[nodiscard]] const std::vector<std::string>& run_signal_names();

struct SignalQuery {
  std::vector<std::string> names;  ///< requested, in the order given, unique; default all
  int decimate = 1;
  bool csv = false;
};
/// ?names=aref,a&decimate=N&format=json|csv. 422 with field "query.names" (unknown or repeated
/// name, listing the available ones), "query.decimate" (integer 1..1000000) or "query.format".
/// Each name appears at most once, so one answer holds at most one run's signals.
[[nodiscard]] SignalQuery parse_signal_query(
    const Query& query, const std::vector<std::string>& available = run_signal_names());

}  // namespace shakelab::api
