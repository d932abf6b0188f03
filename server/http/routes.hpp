#pragma once
#include "storage/archive.hpp"
/// @file The REST routes of API v1, dispatching to the lab orchestrator.
#include "server/http/router.hpp"

namespace shakelab::server::lab {
class Lab;
}

namespace shakelab::server::http {

class RequestMetrics;

/// Registers every /api/v1 route and /metrics on the router.
void register_routes(Router& router, lab::Lab& lab, RequestMetrics& metrics,
                     std::size_t body_limit_bytes, storage::Archive& archive);

}  // namespace shakelab::server::http
