#pragma once
/// @file The route table: method + path template -> handler, with the minimum role and the
/// query parameters each route takes. It answers 404 and 405 itself, authenticates before
/// dispatch, parses the query strictly (api/query.hpp) and turns every error into
/// problem+json in one place. handle() never throws: whatever a handler or the serialisation
/// of its answer throws becomes a logged 500 problem.
#include <functional>
#include <initializer_list>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "server/http/http_types.hpp"

namespace shakelab::server::http {

using Handler = std::function<Response(RequestContext&)>;
/// Resolves a bearer token to a caller (role kNone when unknown).
using Authenticator = std::function<Caller(const std::string& bearer_token)>;
/// Observes every answered request (metrics, audit log). What it throws is logged and ignored.
using Observer = std::function<void(const RequestContext&, const Response&)>;

struct Route {
  std::string method;   ///< "GET", "POST", "DELETE"
  std::string pattern;  ///< "/api/v1/specs/{id}"
  Role min_role;        ///< kNone: no authentication
  Handler handler;
  std::vector<std::string> query_params;  ///< the only query parameters this route takes
  std::vector<std::string> segments;      ///< pattern split on '/'
};

class Router {
 public:
  /// `query_params` lists the parameters the route reads; any other is 422 query.<name>.
  void add(std::string method, std::string pattern, Role min_role, Handler handler,
           std::initializer_list<std::string_view> query_params = {});
  void add(std::string method, std::string pattern, Role min_role, Handler handler,
           std::span<const std::string_view> query_params);
  /// Fallback for GETs no route matches (static files of the web monitor). Returns false when
  /// it has nothing, and the router answers 404.
  void set_fallback(std::function<bool(RequestContext&, Response&)> fallback);
  void set_authenticator(Authenticator auth) { auth_ = std::move(auth); }
  void set_observer(Observer obs) { observer_ = std::move(obs); }

  /// Answers a request. Throws nothing but what building the fixed 500 answer may throw
  /// (std::bad_alloc), which the session's own guard handles.
  Response handle(const Request& req, const std::string& remote) const;

  /// The caller named by the Authorization header ("Bearer <token>"; the scheme is
  /// case-insensitive, RFC 9110 11.1). REST routes take the token there only.
  Caller authenticate(const Request& req) const;
  /// The caller of a bare token (the WebSocket's ?token=, which browsers need).
  Caller authenticate_token(const std::string& token) const;

  /// Every (method, pattern) served, for the OpenAPI completeness test.
  std::vector<std::pair<std::string, std::string>> routes() const;

 private:
  Response dispatch(RequestContext& ctx) const;
  const Route* match(const std::string& method, const std::vector<std::string>& segs,
                     std::map<std::string, std::string>& params, std::string& allow) const;

  std::vector<Route> routes_;
  std::function<bool(RequestContext&, Response&)> fallback_;
  Authenticator auth_;
  Observer observer_;
};

/// A problem+json response (RFC 7807). Every string is made valid UTF-8 first.
Response problem_response(const Request& req, unsigned status, const std::string& slug,
                          const std::string& title, const std::string& detail,
                          const std::string& instance);

/// The fixed 500 answer of the last-resort guards: built from constants only, so it cannot
/// fail the way the answer it replaces did.
Response internal_error_response(const Request& req);

}  // namespace shakelab::server::http
