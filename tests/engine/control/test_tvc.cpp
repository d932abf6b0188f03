// Eq 24 with SI gains: each error term enters with its own gain and sign.
#include <gtest/gtest.h>

#include "engine/control/tvc.hpp"

namespace shakelab::control {
namespace {

TEST(Tvc, EachTermHasItsGainAndSign) {
  const TvcGains g{1.0, 0.5, 0.25};
  EXPECT_DOUBLE_EQ(tvc_voltage(g, 0.01, 0, 0, 0, 0, 0), 0.01);  // V/m
  EXPECT_DOUBLE_EQ(tvc_voltage(g, 0, 0.2, 0, 0, 0, 0), 0.1);    // V/(m/s)
  EXPECT_DOUBLE_EQ(tvc_voltage(g, 0, 0, 4.0, 0, 0, 0), 1.0);    // V/(m/s^2)
  EXPECT_DOUBLE_EQ(tvc_voltage(g, 0, 0, 0, 0.01, 0.2, 4.0), -1.11);
  // Tracking exactly: no correction.
  EXPECT_DOUBLE_EQ(tvc_voltage(g, 0.02, -0.3, 7.0, 0.02, -0.3, 7.0), 0.0);
}

TEST(Tvc, HighGainsOfSectionFour) {
  const TvcGains g{3.0, 2.0, 1.0};
  EXPECT_DOUBLE_EQ(tvc_voltage(g, 0.001, 0.01, 0.1, 0, 0, 0), 3e-3 + 2e-2 + 1e-1);
}

}  // namespace
}  // namespace shakelab::control
