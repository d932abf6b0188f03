#include "api/token_view.hpp"

namespace shakelab::api {
namespace {

nlohmann::json optional_text(const std::optional<std::string>& s) {
  return s ? nlohmann::json(*s) : nlohmann::json(nullptr);
}

}  // namespace

nlohmann::json to_json(const TokenView& t) {
  return {{"id", t.id},
          {"name", t.name},
          {"role", t.role},
          {"created_at", t.created_at},
          {"last_used_at", optional_text(t.last_used_at)},
          {"revoked_at", optional_text(t.revoked_at)},
          {"active", !t.revoked_at.has_value()}};
}

}  // namespace shakelab::api
