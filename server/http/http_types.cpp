#include "server/http/http_types.hpp"

#include "api/utf8.hpp"

namespace shakelab::server::http {

boost::optional<std::pair<Body::writer::const_buffers_type, bool>> Body::writer::get(
    boost::beast::error_code& ec) {
  ec = {};
  if (done_) return boost::none;
  if (!body_.producer) {
    done_ = true;
    return {{const_buffers_type{body_.data(), body_.size()}, false}};
  }
  piece_.clear();
  bool more = false;
  try {
    more = body_.producer(piece_);
  } catch (...) {
    // The head is already on the wire: all that can be done is to cut the connection, which
    // the client sees as a truncated chunked body, never as a complete wrong answer.
    ec = boost::beast::http::error::bad_chunk;
    return boost::none;
  }
  done_ = !more;
  if (piece_.empty() && !more) return boost::none;
  return {{const_buffers_type{piece_.data(), piece_.size()}, more}};
}

Response text_response(const Request& req, bhttp::status status, std::string body,
                       const std::string& content_type) {
  Response res{status, req.version()};
  res.set(bhttp::field::server, "shakelab");
  res.set(bhttp::field::content_type, content_type);
  res.set(bhttp::field::cache_control, "no-store");
  res.keep_alive(req.keep_alive());
  res.body() = std::move(body);
  res.prepare_payload();
  return res;
}

Response json_response(const Request& req, bhttp::status status, std::string body) {
  return text_response(req, status, std::move(body), "application/json");
}

Response streamed_response(const Request& req, bhttp::status status,
                           const std::string& content_type,
                           std::function<bool(std::string&)> producer) {
  Response res{status, req.version()};
  res.set(bhttp::field::server, "shakelab");
  res.set(bhttp::field::content_type, content_type);
  res.set(bhttp::field::cache_control, "no-store");
  res.body().producer = std::move(producer);
  if (req.version() >= 11) {
    res.keep_alive(req.keep_alive());
    res.chunked(true);
  } else {
    res.keep_alive(false);  // HTTP/1.0 has no chunks: the end of the body is the close
  }
  return res;
}

std::optional<std::string> decode_segment(std::string_view s) {
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '%') {
      out += s[i];
      continue;
    }
    if (i + 2 >= s.size()) return std::nullopt;
    const int h = hex(s[i + 1]), l = hex(s[i + 2]);
    if (h < 0 || l < 0) return std::nullopt;
    out += static_cast<char>(h * 16 + l);
    i += 2;
  }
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

}  // namespace shakelab::server::http
