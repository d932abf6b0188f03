#include "storage/records.hpp"

#include <array>
#include <stdexcept>
#include <string>
#include <utility>

namespace shakelab::storage {

namespace {

template <typename E, std::size_t N>
E parse(const std::array<std::pair<E, std::string_view>, N>& table, std::string_view text,
        const char* what) {
  for (const auto& [value, name] : table) {
    if (name == text) return value;
  }
  // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on chained operator+ here.
  std::string msg = "unknown ";
  msg.append(what).append(" '").append(text).append("' (expected");
  for (const auto& [value, name] : table) msg.append(" ").append(name);
  msg.append(")");
  throw std::invalid_argument(msg);
}

template <typename E, std::size_t N>
std::string_view name_of(const std::array<std::pair<E, std::string_view>, N>& table, E value) {
  for (const auto& [v, name] : table) {
    if (v == value) return name;
  }
  throw std::invalid_argument("enumeration value out of range: " +
                              std::to_string(static_cast<int>(value)));
}

constexpr std::array<std::pair<IdentificationStatus, std::string_view>, 6> kIdentificationStatus{{
    {IdentificationStatus::kQueued, "queued"},
    {IdentificationStatus::kRunning, "running"},
    {IdentificationStatus::kCompleted, "completed"},
    {IdentificationStatus::kAborted, "aborted"},
    {IdentificationStatus::kFailed, "failed"},
    {IdentificationStatus::kInterrupted, "interrupted"},
}};

constexpr std::array<std::pair<RunStatus, std::string_view>, 6> kRunStatus{{
    {RunStatus::kQueued, "queued"},
    {RunStatus::kRunning, "running"},
    {RunStatus::kCompleted, "completed"},
    {RunStatus::kAborted, "aborted"},
    {RunStatus::kFailed, "failed"},
    {RunStatus::kInterrupted, "interrupted"},
}};

constexpr std::array<std::pair<Role, std::string_view>, 3> kRole{{
    {Role::kViewer, "viewer"},
    {Role::kOperator, "operator"},
    {Role::kEngineer, "engineer"},
}};

}  // namespace

std::string_view to_string(IdentificationStatus status) {
  return name_of(kIdentificationStatus, status);
}
std::string_view to_string(RunStatus status) { return name_of(kRunStatus, status); }
std::string_view to_string(Role role) { return name_of(kRole, role); }

IdentificationStatus parse_identification_status(std::string_view text) {
  return parse(kIdentificationStatus, text, "identification status");
}
RunStatus parse_run_status(std::string_view text) { return parse(kRunStatus, text, "run status"); }
Role parse_role(std::string_view text) { return parse(kRole, text, "role"); }

void validate(const Page& page) {
  if (page.limit < 0 || page.offset < 0) {
    throw std::invalid_argument("page limit " + std::to_string(page.limit) + " and offset " +
                                std::to_string(page.offset) + " must be >= 0");
  }
}

}  // namespace shakelab::storage

namespace shakelab::storage {

void validate_table_name(std::string_view name) {
  if (name.empty() || name.size() > 64) {
    throw std::invalid_argument("table name must be 1 to 64 characters, got " +
                                std::to_string(name.size()));
  }
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok) {
      throw std::invalid_argument(
          "table name may hold only letters, digits, '.', '_' and '-' (got a byte 0x" +
          [&] {
            static const char* hex = "0123456789abcdef";
            const auto u = static_cast<unsigned char>(c);
            return std::string{hex[u >> 4], hex[u & 15]};
          }() +
          ")");
    }
  }
}

}  // namespace shakelab::storage
