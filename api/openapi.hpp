#pragma once
/// @file The OpenAPI 3.0.3 document served at GET /api/v1/openapi.json: every route of
/// CONTRACT.md with its parameters, request schemas (matching the parse_* functions: required
/// fields, bounds, additionalProperties false), responses including problem+json, the bearerAuth
/// scheme and the minimum role of each operation (`x-min-role`). Built once, immutable.
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace shakelab::api {

/// The document (built on first use; thread-safe static initialisation).
[[nodiscard]] const nlohmann::json& openapi_document();

/// Every (METHOD, path template) pair documented, e.g. {"GET", "/api/v1/runs/{id}"}; a server
/// test checks every served route is in this list.
[[nodiscard]] std::vector<std::pair<std::string, std::string>> documented_routes();

}  // namespace shakelab::api
