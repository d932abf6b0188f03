#pragma once
/// @file What a route handler sees of a request and what it returns.
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include <boost/asio/buffer.hpp>
#include <boost/beast/http.hpp>
#include <boost/optional.hpp>

#include "api/query.hpp"

namespace shakelab::server::http {

namespace bhttp = boost::beast::http;

/// A response body: a string, or a producer that writes it piece by piece, so a large answer
/// (archived signals) goes out in chunks without the whole text in memory at once.
struct Body {
  /// The string is the body unless `producer` is set. The producer appends the next piece to
  /// its argument (which comes in empty) and returns false once that piece is the last. It
  /// runs on the session's strand while the response is written; if it throws, the
  /// connection is closed (the status line is already out).
  struct value_type : std::string {
    using std::string::string;
    using std::string::operator=;
    value_type() = default;
    value_type(std::string s) : std::string(std::move(s)) {}  // NOLINT: a string is a body
    std::function<bool(std::string&)> producer;
  };

  static std::uint64_t size(const value_type& v) { return v.size(); }

  class writer {
   public:
    using const_buffers_type = boost::asio::const_buffer;
    template <bool isRequest, class Fields>
    writer(const bhttp::header<isRequest, Fields>&, const value_type& body) : body_(body) {}
    void init(boost::beast::error_code& ec) { ec = {}; }
    boost::optional<std::pair<const_buffers_type, bool>> get(boost::beast::error_code& ec);

   private:
    const value_type& body_;
    std::string piece_;
    bool done_ = false;
  };
};

using Request = bhttp::request<bhttp::string_body>;
using Response = bhttp::response<Body>;

enum class Role { kNone = 0, kViewer = 1, kOperator = 2, kEngineer = 3 };

/// The role's name as tokens, problems and the OpenAPI document's x-min-role spell it
/// ("none" for kNone).
[[nodiscard]] const char* role_name(Role role);

struct Caller {
  Role role = Role::kNone;
  std::string name;  ///< token name, for the audit log
  long long token_id = 0;
};

struct RequestContext {
  explicit RequestContext(const Request& r) : req(r) {}
  const Request& req;
  std::string path;       ///< decoded path without the query, valid UTF-8 (for messages)
  std::string raw_path;   ///< the target's path as received, before any decoding
  std::string raw_query;  ///< the target after '?', as received
  api::Query query;       ///< parsed strictly once a route matched (api/query.hpp)
  std::map<std::string, std::string> params;  ///< path parameters ({id}), decoded
  std::string remote;                         ///< peer address
  Caller caller;
  std::string route;  ///< the matched route template, for metrics
  /// What a state-changing handler did, in words, for its audit entry (e.g. what a deletion
  /// freed); empty: the entry names the request only.
  std::string audit_detail;
};

/// Builds a JSON response with the given status.
Response json_response(const Request& req, bhttp::status status, std::string body);
/// Builds a response with any content type.
Response text_response(const Request& req, bhttp::status status, std::string body,
                       const std::string& content_type);
/// A response whose body `producer` writes piece by piece (chunked on HTTP/1.1; on HTTP/1.0
/// the connection is closed after it).
Response streamed_response(const Request& req, bhttp::status status,
                           const std::string& content_type,
                           std::function<bool(std::string&)> producer);

/// Strict percent-decoding of one path segment ('+' stays '+'): nullopt for a malformed
/// escape.
std::optional<std::string> decode_segment(std::string_view segment);

}  // namespace shakelab::server::http
