#pragma once
/// @file The run report as one self-contained HTML page: test conditions, the server's verdict
/// with its reasons, time histories, TRS against RRS, PSD against its band, the error spectrum
/// and every metric. Inline CSS and SVG only: the page loads nothing and runs no script. Every
/// string from the archive is escaped (report/html.hpp).
#include <string>

#include "server/report/report_data.hpp"

namespace shakelab::server::report {

/// The page for `data` (gather_report); `version` is the server's.
[[nodiscard]] std::string render_report(const ReportData& data, const std::string& version);

/// The verdict word of a finished run, as the Python client states it: "PASS", "FAIL",
/// "INCOMPLETE" (did not complete: never passes) or "NO CRITERIA" (completed, none stated).
[[nodiscard]] std::string verdict_word(const nlohmann::json& run);

/// The section of the test conditions (report/conditions.cpp).
[[nodiscard]] std::string conditions_section(const ReportData& data);

/// j[key], or null when j is not an object or has no such key.
[[nodiscard]] const nlohmann::json& at(const nlohmann::json& j, const char* key);
/// j[index] of an array, or null.
[[nodiscard]] const nlohmann::json& at(const nlohmann::json& j, std::size_t index);

/// "key value, key value" of an object's scalars (nested objects left out), escaped.
[[nodiscard]] std::string pairs(const nlohmann::json& obj);

/// A JSON scalar as text for a cell: numbers by report::number, strings escaped, null "n/a";
/// an array or object as its compact JSON text, escaped.
[[nodiscard]] std::string cell(const nlohmann::json& v);

}  // namespace shakelab::server::report
