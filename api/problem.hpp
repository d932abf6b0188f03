#pragma once
/// @file RFC 7807 problem details: the one error type of the API. Every request handler throws
/// ApiError (or lets std::invalid_argument escape, which the server maps to 422); the server turns
/// it into an `application/problem+json` response in one place. Not real-time code.
#include <exception>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace shakelab::api {

/// One offending field. `field` is a JSON Pointer into the request body ("/reference/band_hz/1"),
/// or `query.<name>` for a query parameter.
struct FieldError {
  std::string field;
  std::string message;
};

/// RFC 7807 problem. `type` is a full URI (kProblemTypeBase + slug).
struct Problem {
  int status = 500;
  std::string type;
  std::string title;
  std::string detail;
  std::string instance;  ///< the request path; filled by the server
  std::vector<FieldError> errors;
  std::string allow;  ///< 405 only: the value of the Allow header ("GET, POST")
};

inline constexpr std::string_view kProblemTypeBase = "https://shakelab.dev/problems/";
inline constexpr std::string_view kProblemContentType = "application/problem+json";

/// The exception every API function throws for a client-visible error.
class ApiError : public std::exception {
 public:
  explicit ApiError(Problem problem);
  [[nodiscard]] const Problem& problem() const noexcept { return problem_; }
  [[nodiscard]] Problem& problem() noexcept { return problem_; }
  [[nodiscard]] int status() const noexcept { return problem_.status; }
  [[nodiscard]] const char* what() const noexcept override { return what_.c_str(); }

 private:
  Problem problem_;
  std::string what_;
};

/// Builds a Problem of a given slug ("validation", "conflict", ...) and status.
[[nodiscard]] Problem make_problem(int status, std::string_view slug, std::string title,
                                   std::string detail);

// Factories: each returns the ApiError to throw, e.g. `throw not_found("run 7 does not exist")`.
[[nodiscard]] ApiError bad_request(std::string detail);
/// 400 malformed-json; `byte` is the 0-based byte offset where parsing failed.
[[nodiscard]] ApiError malformed_json(std::string detail, std::size_t byte);
[[nodiscard]] ApiError unauthorized(std::string detail = "missing or invalid bearer token");
[[nodiscard]] ApiError forbidden(std::string detail);
[[nodiscard]] ApiError not_found(std::string detail);
/// 405; `allow` is the value of the Allow header the server must send ("GET, POST").
[[nodiscard]] ApiError method_not_allowed(std::string detail, std::string allow);
[[nodiscard]] ApiError conflict(std::string detail);
[[nodiscard]] ApiError payload_too_large(std::size_t limit_bytes);
[[nodiscard]] ApiError unsupported_media_type(std::string_view content_type);
/// 422 validation naming one field (JSON Pointer or query.<name>); detail = message.
[[nodiscard]] ApiError validation(std::string field, std::string message);
/// 422 with several field errors at once.
[[nodiscard]] ApiError validation(std::vector<FieldError> errors);
[[nodiscard]] ApiError internal(std::string detail = "internal error");

/// `{"type","title","status","detail","instance","errors":[{"field","message"}]}`. `instance` is
/// omitted when empty, `errors` when there are none; a 405 also carries `allow`.
[[nodiscard]] nlohmann::json to_json(const Problem& problem);

}  // namespace shakelab::api
