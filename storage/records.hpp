#pragma once
/// @file
/// Plain records exchanged with the repositories, and the status enumerations of the archive.
/// Documents (JSON produced by the server) are opaque text here. Times are RFC 3339 UTC text.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace shakelab::storage {

/// A page of a list: at most `limit` rows after skipping `offset`. Lists are newest first
/// (descending id). Negative values throw std::invalid_argument.
struct Page {
  std::int64_t limit = 50;
  std::int64_t offset = 0;
};

enum class IdentificationStatus { kQueued, kRunning, kCompleted, kFailed, kInterrupted };
enum class RunStatus { kQueued, kRunning, kCompleted, kAborted, kFailed, kInterrupted };
enum class Role { kViewer, kOperator, kEngineer };

/// Names as stored and as the API spells them: "queued", "running", ...
std::string_view to_string(IdentificationStatus status);
std::string_view to_string(RunStatus status);
std::string_view to_string(Role role);

/// Inverse of to_string; throws std::invalid_argument naming the unknown text.
IdentificationStatus parse_identification_status(std::string_view text);
RunStatus parse_run_status(std::string_view text);
Role parse_role(std::string_view text);

/// Throws std::invalid_argument for a negative limit or offset.
void validate(const Page& page);

}  // namespace shakelab::storage
