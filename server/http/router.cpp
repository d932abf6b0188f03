#include "server/http/router.hpp"

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "api/problem.hpp"
#include "storage/errors.hpp"
#include "api/utf8.hpp"

namespace shakelab::server::http {
namespace {

/// Splits a route pattern on '/' (patterns are canonical: no empty segments).
std::vector<std::string> split_pattern(const std::string& path) {
  std::vector<std::string> out;
  std::size_t start = 1;
  while (start <= path.size()) {
    std::size_t end = path.find('/', start);
    if (end == std::string::npos) end = path.size();
    if (end > start) out.push_back(path.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

/// The decoded segments of a request path, or nullopt when the path is not canonical: it must
/// start with '/', have no empty segment ("//", a trailing '/') and only well-formed
/// %-escapes. A decoded segment may hold '/' ("%2f"): it then matches no literal segment and
/// no id, so it cannot reach another route.
std::optional<std::vector<std::string>> request_segments(std::string_view raw) {
  if (raw.empty() || raw.front() != '/') return std::nullopt;
  std::vector<std::string> out;
  if (raw == "/") return out;
  std::size_t start = 1;
  while (start <= raw.size()) {
    std::size_t end = raw.find('/', start);
    if (end == std::string_view::npos) end = raw.size();
    if (end == start) return std::nullopt;
    auto seg = decode_segment(raw.substr(start, end - start));
    if (!seg) return std::nullopt;
    out.push_back(std::move(*seg));
    start = end + 1;
  }
  return out;
}

Response from_problem(const Request& req, const api::Problem& p) {
  // api::to_json makes every string valid UTF-8; replace is the second line of defence.
  Response res =
      text_response(req, static_cast<bhttp::status>(p.status),
                    api::to_json(p).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace),
                    "application/problem+json");
  if (!p.allow.empty()) res.set(bhttp::field::allow, p.allow);
  return res;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return true;
}

}  // namespace

Response problem_response(const Request& req, unsigned status, const std::string& slug,
                          const std::string& title, const std::string& detail,
                          const std::string& instance) {
  api::Problem p = api::make_problem(static_cast<int>(status), slug, title, detail);
  p.instance = instance;
  return from_problem(req, p);
}

Response internal_error_response(const Request& req) {
  Response res{bhttp::status::internal_server_error, req.version()};
  res.set(bhttp::field::server, "shakelab");
  res.set(bhttp::field::content_type, "application/problem+json");
  res.set(bhttp::field::cache_control, "no-store");
  res.keep_alive(false);
  res.body() =
      R"({"type":"https://shakelab.dev/problems/internal","title":"Internal server error",)"
      R"("status":500,"detail":"the server could not complete the request; see its log"})";
  res.prepare_payload();
  return res;
}

void Router::add(std::string method, std::string pattern, Role min_role, Handler handler,
                 std::initializer_list<std::string_view> query_params) {
  add(std::move(method), std::move(pattern), min_role, std::move(handler),
      std::span<const std::string_view>(query_params.begin(), query_params.size()));
}

void Router::add(std::string method, std::string pattern, Role min_role, Handler handler,
                 std::span<const std::string_view> query_params) {
  Route r{std::move(method), std::move(pattern), min_role, std::move(handler), {}, {}};
  for (auto q : query_params) r.query_params.emplace_back(q);
  r.segments = split_pattern(r.pattern);
  routes_.push_back(std::move(r));
}

void Router::set_fallback(std::function<bool(RequestContext&, Response&)> fallback) {
  fallback_ = std::move(fallback);
}

const Route* Router::match(const std::string& method, const std::vector<std::string>& segs,
                           std::map<std::string, std::string>& params, std::string& allow) const {
  const Route* found = nullptr;
  for (const auto& r : routes_) {
    if (r.segments.size() != segs.size()) continue;
    std::map<std::string, std::string> p;
    bool ok = true;
    for (std::size_t i = 0; i < segs.size() && ok; ++i) {
      const auto& t = r.segments[i];
      if (t.size() > 2 && t.front() == '{' && t.back() == '}')
        p[t.substr(1, t.size() - 2)] = segs[i];
      else
        ok = (t == segs[i]);
    }
    if (!ok) continue;
    if (!allow.empty()) allow += ", ";
    allow += r.method;
    if (!found && (r.method == method || (method == "HEAD" && r.method == "GET"))) {
      found = &r;
      params = std::move(p);
    }
  }
  return found;
}

Caller Router::authenticate_token(const std::string& token) const {
  if (token.empty() || token.size() > 512 || !auth_) return Caller{};
  return auth_(token);
}

Caller Router::authenticate(const Request& req) const {
  auto [first, last] = req.equal_range(bhttp::field::authorization);
  if (first == last || std::next(first) != last) return Caller{};  // none, or ambiguous
  const std::string_view v(first->value().data(), first->value().size());
  const auto sp = v.find(' ');
  if (sp == std::string_view::npos || !iequals(v.substr(0, sp), "Bearer")) return Caller{};
  std::string_view token = v.substr(sp + 1);
  while (!token.empty() && token.front() == ' ') token.remove_prefix(1);
  return authenticate_token(std::string(token));
}

Response Router::dispatch(RequestContext& ctx) const {
  const Request& req = ctx.req;
  const std::string method(req.method_string());
  try {
    const auto segs = request_segments(ctx.raw_path);
    if (ctx.raw_path.empty() || ctx.raw_path.front() != '/') {
      throw api::bad_request("the request target must be a path starting with '/'");
    }
    std::string allow;
    const Route* r = segs ? match(method, *segs, ctx.params, allow) : nullptr;
    if (!r) {
      if (!allow.empty()) {
        // CONTRACT.md: the 405 body carries "allow" too, the same value as the header.
        throw api::method_not_allowed(
            method + " is not allowed on " + api::printable(ctx.path) + "; allowed: " + allow,
            allow);
      }
      Response res;
      if ((method == "GET" || method == "HEAD") && fallback_ && fallback_(ctx, res)) {
        ctx.route = "(static)";
        return res;
      }
      throw api::not_found("no resource at " + api::printable(ctx.path));
    }
    ctx.route = r->pattern;
    if (r->min_role != Role::kNone) {
      ctx.caller = authenticate(req);
      if (ctx.caller.role == Role::kNone) {
        Response res = problem_response(
            req, 401, "unauthorized", "Unauthorized",
            "a valid bearer token is required in the Authorization header (Bearer ...)", ctx.path);
        res.set(bhttp::field::www_authenticate, "Bearer realm=\"shakelab\"");
        return res;
      }
      if (static_cast<int>(ctx.caller.role) < static_cast<int>(r->min_role)) {
        throw api::forbidden(std::string("this operation needs the ") + role_name(r->min_role) +
                             " role; the token has " + role_name(ctx.caller.role));
      }
    }
    ctx.query = api::Query::parse(ctx.raw_query);
    ctx.query.allow_only(r->query_params);
    return r->handler(ctx);
  } catch (const api::ApiError& e) {
    api::Problem p = e.problem();
    if (p.instance.empty()) p.instance = ctx.path;
    return from_problem(req, p);
  } catch (const storage::NotFound& e) {
    api::Problem p = api::not_found(e.what()).problem();
    p.instance = ctx.path;
    return from_problem(req, p);
  } catch (const storage::Conflict& e) {
    // ForeignTable among them: another table's record is read-only here.
    api::Problem p = api::conflict(e.what()).problem();
    p.instance = ctx.path;
    return from_problem(req, p);
  } catch (const std::invalid_argument& e) {
    // Engine and api validation throw invalid_argument with the offending numbers.
    return problem_response(req, 422, "validation", "Invalid request", e.what(), ctx.path);
  } catch (const std::exception& e) {
    spdlog::error("{} {} failed: {}", api::printable(method, 32), api::printable(ctx.path),
                  api::printable(e.what(), 1024));
    return problem_response(req, 500, "internal", "Internal server error",
                            "the server could not complete the request; see its log", ctx.path);
  } catch (...) {
    spdlog::error("{} {} failed with a non-standard exception", api::printable(method, 32),
                  api::printable(ctx.path));
    return internal_error_response(req);
  }
}

Response Router::handle(const Request& req, const std::string& remote) const {
  Response res;
  std::optional<RequestContext> ctx;
  try {
    const std::string_view target(req.target().data(), req.target().size());
    const auto qpos = target.find('?');
    const std::string_view raw_path = target.substr(0, qpos);
    ctx.emplace(req);
    ctx->raw_path = std::string(raw_path);
    if (qpos != std::string_view::npos) ctx->raw_query = std::string(target.substr(qpos + 1));
    ctx->remote = remote;
    ctx->route = "(unmatched)";
    auto decoded = decode_segment(raw_path);
    ctx->path = api::to_valid_utf8(decoded ? *decoded : std::string(raw_path));
    res = dispatch(*ctx);
    if (req.method() == bhttp::verb::head) {
      res.body().clear();
      if (res.body().producer) {
        res.body().producer = nullptr;
        res.chunked(false);
      }
    }
  } catch (...) {
    // Only reached when building the answer itself failed (memory): the fixed 500.
    spdlog::error("answering a request failed; sending the fixed 500");
    res = internal_error_response(req);
  }
  if (observer_ && ctx) {
    try {
      observer_(*ctx, res);
    } catch (const std::exception& e) {
      spdlog::error("request observer failed: {}", api::printable(e.what(), 1024));
    } catch (...) {
      spdlog::error("request observer failed with a non-standard exception");
    }
  }
  return res;
}

std::vector<std::pair<std::string, std::string>> Router::routes() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& r : routes_) out.emplace_back(r.method, r.pattern);
  return out;
}

}  // namespace shakelab::server::http
