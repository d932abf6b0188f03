#pragma once
/// @file What a route handler sees of a request and what it returns.
#include <map>
#include <string>

#include <boost/beast/http.hpp>

namespace shakelab::server::http {

namespace bhttp = boost::beast::http;
using Request = bhttp::request<bhttp::string_body>;
using Response = bhttp::response<bhttp::string_body>;

enum class Role { kNone = 0, kViewer = 1, kOperator = 2, kEngineer = 3 };

struct Caller {
  Role role = Role::kNone;
  std::string name;  ///< token name, for the audit log
  long long token_id = 0;
};

struct RequestContext {
  const Request& req;
  std::string path;                           ///< target without the query
  std::map<std::string, std::string> query;   ///< decoded query parameters
  std::map<std::string, std::string> params;  ///< path parameters ({id})
  std::string remote;                         ///< peer address
  Caller caller;
  std::string route;  ///< the matched route template, for metrics
};

/// Builds a JSON response with the given status.
Response json_response(const Request& req, bhttp::status status, std::string body);
/// Builds a response with any content type.
Response text_response(const Request& req, bhttp::status status, std::string body,
                       const std::string& content_type);

/// Percent-decodes a URL component; '+' is a space in query strings.
std::string url_decode(const std::string& s, bool plus_is_space);
/// Splits "a=1&b=2" into decoded pairs.
std::map<std::string, std::string> parse_query(const std::string& q);

}  // namespace shakelab::server::http
