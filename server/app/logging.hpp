#pragma once
/// @file The service's log format: readable text for a terminal, or one JSON object per line
/// (server.log_format "json", --log-format json) for log collectors (journald, Loki, Elastic).
#include <string>

namespace shakelab::server {

/// Sets spdlog's default logger's level ("trace".."off") and format ("text" | "json").
/// JSON lines: {"time": RFC 3339 UTC, "level": "info", "msg": "..."}, the message escaped (and
/// invalid UTF-8 replaced), so any message gives a valid line.
void configure_logging(const std::string& level, const std::string& format);

}  // namespace shakelab::server
