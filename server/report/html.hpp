#pragma once
/// @file Text for the run report's HTML: escaping of every string that reaches the page and the
/// report's number format. Names and texts in a run come from requests (untrusted): they pass
/// through escape() and are shown as text, never as markup.
#include <optional>
#include <string>
#include <string_view>

namespace shakelab::server::report {

/// `text` as HTML character data or a quoted attribute value: & < > " ' become entities, and
/// invalid UTF-8 (an archive older than the UTF-8 checks) becomes U+FFFD.
[[nodiscard]] std::string escape(std::string_view text);

/// A figure with `significant` digits (%g); "n/a" for NaN or infinity.
[[nodiscard]] std::string number(double v, int significant = 4);

/// number() of a value that may be absent ("n/a").
[[nodiscard]] std::string number(const std::optional<double>& v, int significant = 4);

}  // namespace shakelab::server::report
