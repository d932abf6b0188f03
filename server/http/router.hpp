#pragma once
/// @file The route table: method + path template -> handler, with the minimum role each route
/// needs. It answers 404 and 405 itself, authenticates before dispatch and turns every error
/// into problem+json in one place.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "server/http/http_types.hpp"

namespace shakelab::server::http {

using Handler = std::function<Response(RequestContext&)>;
/// Resolves a bearer token to a caller (role kNone when unknown).
using Authenticator = std::function<Caller(const std::string& bearer_token)>;
/// Observes every answered request (metrics, audit log).
using Observer = std::function<void(const RequestContext&, const Response&)>;

struct Route {
  std::string method;   ///< "GET", "POST", "DELETE"
  std::string pattern;  ///< "/api/v1/specs/{id}"
  Role min_role;        ///< kNone: no authentication
  Handler handler;
  std::vector<std::string> segments;  ///< pattern split on '/'
};

class Router {
 public:
  void add(std::string method, std::string pattern, Role min_role, Handler handler);
  /// Fallback for GETs no route matches (static files of the web monitor). Returns false when
  /// it has nothing, and the router answers 404.
  void set_fallback(std::function<bool(RequestContext&, Response&)> fallback);
  void set_authenticator(Authenticator auth) { auth_ = std::move(auth); }
  void set_observer(Observer obs) { observer_ = std::move(obs); }

  /// Answers a request: never throws.
  Response handle(const Request& req, const std::string& remote) const;

  /// Authenticates a request (Authorization header or ?token=) for handlers outside the table
  /// such as the WebSocket upgrade.
  Caller authenticate(const Request& req, const std::map<std::string, std::string>& query) const;

  /// Every (method, pattern) served, for the OpenAPI completeness test.
  std::vector<std::pair<std::string, std::string>> routes() const;

 private:
  const Route* match(const std::string& method, const std::string& path,
                     std::map<std::string, std::string>& params, std::string& allow) const;

  std::vector<Route> routes_;
  std::function<bool(RequestContext&, Response&)> fallback_;
  Authenticator auth_;
  Observer observer_;
};

/// A problem+json response (RFC 7807).
Response problem_response(const Request& req, unsigned status, const std::string& slug,
                          const std::string& title, const std::string& detail,
                          const std::string& instance);

}  // namespace shakelab::server::http
