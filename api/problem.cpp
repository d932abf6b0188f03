#include "api/problem.hpp"

#include <utility>

#include "api/utf8.hpp"

namespace shakelab::api {

ApiError::ApiError(Problem problem)
    : problem_(std::move(problem)),
      what_(std::to_string(problem_.status) + " " + problem_.title + ": " + problem_.detail) {}

Problem make_problem(int status, std::string_view slug, std::string title, std::string detail) {
  Problem p;
  p.status = status;
  p.type = std::string(kProblemTypeBase) + std::string(slug);
  p.title = std::move(title);
  p.detail = std::move(detail);
  return p;
}

ApiError bad_request(std::string detail) {
  return ApiError(make_problem(400, "bad-request", "Bad request", std::move(detail)));
}

ApiError malformed_json(std::string detail, std::size_t byte) {
  return ApiError(make_problem(400, "malformed-json", "Malformed JSON",
                               "byte " + std::to_string(byte) + ": " + detail));
}

ApiError unauthorized(std::string detail) {
  return ApiError(make_problem(401, "unauthorized", "Unauthorized", std::move(detail)));
}

ApiError forbidden(std::string detail) {
  return ApiError(make_problem(403, "forbidden", "Forbidden", std::move(detail)));
}

ApiError not_found(std::string detail) {
  return ApiError(make_problem(404, "not-found", "Not found", std::move(detail)));
}

ApiError method_not_allowed(std::string detail, std::string allow) {
  Problem p = make_problem(405, "method-not-allowed", "Method not allowed", std::move(detail));
  p.allow = std::move(allow);
  return ApiError(std::move(p));
}

ApiError conflict(std::string detail) {
  return ApiError(make_problem(409, "conflict", "Conflict", std::move(detail)));
}

ApiError payload_too_large(std::size_t limit_bytes) {
  return ApiError(
      make_problem(413, "payload-too-large", "Payload too large",
                   "request body exceeds the limit of " + std::to_string(limit_bytes) + " bytes"));
}

ApiError unsupported_media_type(std::string_view content_type) {
  return ApiError(make_problem(
      415, "unsupported-media-type", "Unsupported media type",
      "content type '" + printable(content_type, 128) +
          "' is not accepted; send application/json (or a +json type), charset utf-8 if any"));
}

ApiError validation(std::string field, std::string message) {
  Problem p = make_problem(422, "validation", "Invalid request", message);
  p.errors.push_back({std::move(field), std::move(message)});
  return ApiError(std::move(p));
}

ApiError validation(std::vector<FieldError> errors) {
  std::string detail = errors.empty() ? "invalid request" : errors.front().message;
  if (errors.size() > 1) detail += " (and " + std::to_string(errors.size() - 1) + " more)";
  Problem p = make_problem(422, "validation", "Invalid request", std::move(detail));
  p.errors = std::move(errors);
  return ApiError(std::move(p));
}

ApiError internal(std::string detail) {
  return ApiError(make_problem(500, "internal", "Internal server error", std::move(detail)));
}

nlohmann::json to_json(const Problem& problem) {
  // Details quote what the client sent (paths, values, keys): made valid UTF-8 here, once, so
  // no message can make the answer unserialisable.
  const auto u = [](const std::string& s) { return to_valid_utf8(s); };
  nlohmann::json j = {{"type", u(problem.type)},
                      {"title", u(problem.title)},
                      {"status", problem.status},
                      {"detail", u(problem.detail)}};
  if (!problem.instance.empty()) j["instance"] = u(problem.instance);
  if (!problem.allow.empty()) j["allow"] = u(problem.allow);
  nlohmann::json errs = nlohmann::json::array();
  for (const auto& e : problem.errors) {
    errs.push_back({{"field", u(e.field)}, {"message", u(e.message)}});
  }
  if (!errs.empty()) j["errors"] = std::move(errs);
  return j;
}

}  // namespace shakelab::api
