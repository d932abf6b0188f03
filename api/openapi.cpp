#include "api/openapi.hpp"

#include <algorithm>
#include <cctype>
#include <string_view>

namespace shakelab::api {
namespace detail {
extern const std::string_view kOpenApiText;  // openapi_text.cpp, generated from openapi.json
}

namespace {
constexpr const char* kMethods[] = {"get", "put", "post", "delete", "patch", "head", "options"};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}
std::string upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return s;
}
}  // namespace

const nlohmann::json& openapi_document() {
  static const nlohmann::json doc = [] {
    auto d = nlohmann::json::parse(detail::kOpenApiText);
    d["info"]["version"] = SHAKELAB_VERSION;
    return d;
  }();
  return doc;
}

std::vector<std::pair<std::string, std::string>> documented_routes() {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& [path, item] : openapi_document().at("paths").items()) {
    for (const char* m : kMethods)
      if (item.contains(m)) out.emplace_back(upper(m), path);
  }
  return out;
}

std::string documented_role(const std::string& method, const std::string& path) {
  const auto& paths = openapi_document().at("paths");
  const auto item = paths.find(path);
  if (item == paths.end()) return "";
  const auto op = item->find(lower(method));
  if (op == item->end()) return "";
  if (op->contains("security") && op->at("security").empty()) return "none";
  return op->value("x-min-role", "");
}

}  // namespace shakelab::api
