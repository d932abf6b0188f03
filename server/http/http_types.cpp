#include "server/http/http_types.hpp"

namespace shakelab::server::http {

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

std::string url_decode(const std::string& s, bool plus_is_space) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (c == '+' && plus_is_space) {
      out += ' ';
    } else if (c == '%' && i + 2 < s.size() &&
               std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
               std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += c;
    }
  }
  return out;
}

std::map<std::string, std::string> parse_query(const std::string& q) {
  std::map<std::string, std::string> out;
  std::size_t pos = 0;
  while (pos <= q.size()) {
    std::size_t amp = q.find('&', pos);
    if (amp == std::string::npos) amp = q.size();
    const std::string part = q.substr(pos, amp - pos);
    if (!part.empty()) {
      const std::size_t eq = part.find('=');
      if (eq == std::string::npos)
        out[url_decode(part, true)] = "";
      else
        out[url_decode(part.substr(0, eq), true)] = url_decode(part.substr(eq + 1), true);
    }
    pos = amp + 1;
  }
  return out;
}

}  // namespace shakelab::server::http
