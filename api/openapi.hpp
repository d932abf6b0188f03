#pragma once
/// @file The OpenAPI 3.1 document of API v1, served at GET /api/v1/openapi.json. Its one source
/// is the checked-in api/openapi.json (embedded at build): every route with its parameters,
/// request and response schemas (JSON Schema 2020-12), problem+json errors, the bearerAuth
/// scheme and each operation's minimum role (`x-min-role`). The server's route table is checked
/// against it (tests/server), and the integration suite validates every response against it.
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace shakelab::api {

/// The document with info.version set to the project's version (parsed on first use;
/// thread-safe static initialisation). Immutable.
[[nodiscard]] const nlohmann::json& openapi_document();

/// Every (METHOD, path template) pair documented, e.g. {"GET", "/api/v1/runs/{id}"}.
[[nodiscard]] std::vector<std::pair<std::string, std::string>> documented_routes();

/// The minimum role of a documented operation ("none" for the open ones, else x-min-role);
/// empty when the operation is not documented.
[[nodiscard]] std::string documented_role(const std::string& method, const std::string& path);

}  // namespace shakelab::api
