#include "server/http/token_routes.hpp"

#include "api/mapping.hpp"
#include "api/problem.hpp"
#include "api/query.hpp"
#include "api/token_view.hpp"
#include "server/auth/token_admin.hpp"

namespace shakelab::server::http {
using bhttp::status;
using nlohmann::json;

namespace {

json view(const storage::TokenRecord& t) {
  return api::to_json(api::TokenView{t.id, t.name, std::string(storage::to_string(t.role)),
                                     t.created_at, t.last_used_at, t.revoked_at});
}

Response ok(const RequestContext& c, const json& j) {
  // Token names may predate the UTF-8 checks: replace, never throw.
  return json_response(c.req, status::ok, j.dump(-1, ' ', false, json::error_handler_t::replace));
}

}  // namespace

Response list_tokens(RouteDeps& d, RequestContext& c) {
  const auto page = api::parse_pagination(c.query);
  const auto all = d.tokens.list();
  json items = json::array();
  const auto first = std::min<std::size_t>(all.size(), static_cast<std::size_t>(page.offset));
  for (std::size_t i = first; i < all.size() && items.size() < std::size_t(page.limit); ++i)
    items.push_back(view(all[i]));
  return ok(c, api::list_to_json(std::move(items), static_cast<std::int64_t>(all.size()), page));
}

Response get_token(RouteDeps& d, RequestContext& c) {
  return ok(c, view(d.tokens.get(api::parse_id(c.params.at("id"), "token"))));
}

Response revoke_token(RouteDeps& d, RequestContext& c) {
  return ok(c, view(d.tokens.revoke(api::parse_id(c.params.at("id"), "token"))));
}

}  // namespace shakelab::server::http
