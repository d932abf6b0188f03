#include "server/http/router.hpp"

#include <sstream>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "api/problem.hpp"

namespace shakelab::server::http {
namespace {

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> out;
  std::stringstream ss(path);
  std::string seg;
  while (std::getline(ss, seg, '/'))
    if (!seg.empty()) out.push_back(seg);
  return out;
}

const char* role_name(Role r) {
  switch (r) {
    case Role::kViewer:
      return "viewer";
    case Role::kOperator:
      return "operator";
    case Role::kEngineer:
      return "engineer";
    default:
      return "none";
  }
}

Response from_problem(const Request& req, const api::Problem& p) {
  Response res = text_response(req, static_cast<bhttp::status>(p.status), api::to_json(p).dump(),
                               "application/problem+json");
  return res;
}

}  // namespace

Response problem_response(const Request& req, unsigned status, const std::string& slug,
                          const std::string& title, const std::string& detail,
                          const std::string& instance) {
  api::Problem p = api::make_problem(static_cast<int>(status), slug, title, detail);
  p.instance = instance;
  return from_problem(req, p);
}

void Router::add(std::string method, std::string pattern, Role min_role, Handler handler) {
  Route r{std::move(method), std::move(pattern), min_role, std::move(handler), {}};
  r.segments = split_path(r.pattern);
  routes_.push_back(std::move(r));
}

void Router::set_fallback(std::function<bool(RequestContext&, Response&)> fallback) {
  fallback_ = std::move(fallback);
}

const Route* Router::match(const std::string& method, const std::string& path,
                           std::map<std::string, std::string>& params, std::string& allow) const {
  const auto segs = split_path(path);
  const Route* found = nullptr;
  for (const auto& r : routes_) {
    if (r.segments.size() != segs.size()) continue;
    std::map<std::string, std::string> p;
    bool ok = true;
    for (std::size_t i = 0; i < segs.size() && ok; ++i) {
      const auto& t = r.segments[i];
      if (t.size() > 2 && t.front() == '{' && t.back() == '}')
        p[t.substr(1, t.size() - 2)] = url_decode(segs[i], false);
      else
        ok = (t == segs[i]);
    }
    if (!ok) continue;
    if (!allow.empty()) allow += ", ";
    allow += r.method;
    if (r.method == method || (method == "HEAD" && r.method == "GET")) {
      if (!found) {
        found = &r;
        params = std::move(p);
      }
    }
  }
  return found;
}

Caller Router::authenticate(const Request& req,
                            const std::map<std::string, std::string>& query) const {
  std::string token;
  auto it = req.find(bhttp::field::authorization);
  if (it != req.end()) {
    const std::string v(it->value());
    static const std::string kBearer = "Bearer ";
    if (v.size() > kBearer.size() && v.compare(0, kBearer.size(), kBearer) == 0)
      token = v.substr(kBearer.size());
  } else if (auto q = query.find("token"); q != query.end()) {
    token = q->second;
  }
  if (token.empty() || !auth_) return Caller{};
  return auth_(token);
}

Response Router::handle(const Request& req, const std::string& remote) const {
  const std::string target(req.target());
  const auto qpos = target.find('?');
  RequestContext ctx{req,
                     url_decode(target.substr(0, qpos), false),
                     qpos == std::string::npos ? std::map<std::string, std::string>{}
                                               : parse_query(target.substr(qpos + 1)),
                     {},
                     remote,
                     {},
                     "(unmatched)"};
  const std::string method(req.method_string());
  Response res;
  try {
    std::string allow;
    const Route* r = match(method, ctx.path, ctx.params, allow);
    if (!r) {
      if (!allow.empty()) {
        // CONTRACT.md: the 405 body carries "allow" too, the same value as the header.
        api::Problem p =
            api::method_not_allowed(
                method + " is not allowed on " + ctx.path + "; allowed: " + allow, allow)
                .problem();
        p.instance = ctx.path;
        res = from_problem(req, p);
        res.set(bhttp::field::allow, allow);
      } else if ((method == "GET" || method == "HEAD") && fallback_ && fallback_(ctx, res)) {
        ctx.route = "(static)";
      } else {
        res = problem_response(req, 404, "not-found", "Not found", "no resource at " + ctx.path,
                               ctx.path);
      }
    } else {
      ctx.route = r->pattern;
      if (r->min_role != Role::kNone) {
        ctx.caller = authenticate(req, ctx.query);
        if (ctx.caller.role == Role::kNone) {
          res = problem_response(req, 401, "unauthorized", "Unauthorized",
                                 "a valid bearer token is required (Authorization: Bearer ...)",
                                 ctx.path);
          res.set(bhttp::field::www_authenticate, "Bearer realm=\"shakelab\"");
        } else if (static_cast<int>(ctx.caller.role) < static_cast<int>(r->min_role)) {
          res = problem_response(req, 403, "forbidden", "Forbidden",
                                 std::string("this operation needs the ") + role_name(r->min_role) +
                                     " role; the token has " + role_name(ctx.caller.role),
                                 ctx.path);
        } else {
          res = r->handler(ctx);
        }
      } else {
        res = r->handler(ctx);
      }
    }
  } catch (const api::ApiError& e) {
    api::Problem p = e.problem();
    if (p.instance.empty()) p.instance = ctx.path;
    res = from_problem(req, p);
    if (!p.allow.empty()) res.set(bhttp::field::allow, p.allow);
  } catch (const std::invalid_argument& e) {
    // Engine and api validation throw invalid_argument with the offending numbers.
    res = problem_response(req, 422, "validation", "Invalid request", e.what(), ctx.path);
  } catch (const std::exception& e) {
    spdlog::error("{} {} failed: {}", method, ctx.path, e.what());
    res = problem_response(req, 500, "internal", "Internal error",
                           "the server could not complete the request; see its log", ctx.path);
  }
  if (method == "HEAD") res.body().clear();
  if (observer_) observer_(ctx, res);
  return res;
}

std::vector<std::pair<std::string, std::string>> Router::routes() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& r : routes_) out.emplace_back(r.method, r.pattern);
  return out;
}

}  // namespace shakelab::server::http
