#pragma once
/// @file The engineer-only token routes: GET /api/v1/tokens, GET and DELETE /api/v1/tokens/{id}.
#include "server/http/router.hpp"

namespace shakelab::server {
class TokenAdmin;
}

namespace shakelab::server::http {

void register_token_routes(Router& router, TokenAdmin& tokens);

}  // namespace shakelab::server::http
