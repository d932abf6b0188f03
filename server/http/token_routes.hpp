#pragma once
/// @file The engineer-only token handlers of the route table (server/http/routes.cpp):
/// GET /api/v1/tokens, GET and DELETE /api/v1/tokens/{id}. Never the token value or its hash.
#include "server/http/routes.hpp"

namespace shakelab::server::http {

/// GET /api/v1/tokens?limit&offset: a page of every token, oldest first, revoked included.
Response list_tokens(RouteDeps& deps, RequestContext& c);
/// GET /api/v1/tokens/{id}: one token (404 when unknown).
Response get_token(RouteDeps& deps, RequestContext& c);
/// DELETE /api/v1/tokens/{id}: revokes it; 409 when already revoked or the last active engineer
/// token.
Response revoke_token(RouteDeps& deps, RequestContext& c);

}  // namespace shakelab::server::http
