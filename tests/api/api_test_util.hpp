#pragma once
// Helpers shared by the API tests: run a callable and return the ApiError it throws.
#include <functional>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "api/problem.hpp"

namespace shakelab::api::testing {

/// The ApiError f throws, or nullopt (the test then fails at the caller's assertion).
inline std::optional<ApiError> api_error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ApiError& e) {
    return e;
  }
  return std::nullopt;
}

/// Asserts f throws ApiError with this status and first field error `field`.
#define EXPECT_API_ERROR(expr, status_, field_)                                             \
  do {                                                                                      \
    auto err_ = ::shakelab::api::testing::api_error_of([&] { (void)(expr); });              \
    ASSERT_TRUE(err_.has_value()) << "no ApiError from " #expr;                             \
    EXPECT_EQ(err_->status(), (status_)) << err_->what();                                   \
    if (std::string(field_).empty()) {                                                      \
      EXPECT_TRUE(err_->problem().errors.empty()) << err_->what();                          \
    } else {                                                                                \
      ASSERT_FALSE(err_->problem().errors.empty()) << err_->what();                         \
      EXPECT_EQ(err_->problem().errors.front().field, std::string(field_)) << err_->what(); \
    }                                                                                       \
  } while (0)

}  // namespace shakelab::api::testing
