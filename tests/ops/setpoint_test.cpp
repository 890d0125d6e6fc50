// The operator's setpoint rules: what `holdfast setpoint` refuses, the
// vehicle's "hold the last setpoint" rule, and the telemetry decimation.
#include "common/ops/setpoint.h"

#include <gtest/gtest.h>

#include <cmath>

namespace holdfast::ops {
namespace {

OperationsSpec spec() {
  OperationsSpec o;
  o.setpoint_min_m << -50, -50, -1;
  o.setpoint_max_m << 50, 50, 100;
  o.setpoint_max_tilt_rad = 0.5;
  return o;
}

TEST(Setpoint, AValidPoseIsParsedAndItsYawWrapped) {
  std::string why;
  const auto eta = parseSetpoint("1,-2,3.5,0.1,-0.2,7", spec(), &why);
  ASSERT_TRUE(eta.has_value()) << why;
  EXPECT_DOUBLE_EQ((*eta)(0), 1.0);
  EXPECT_DOUBLE_EQ((*eta)(2), 3.5);
  EXPECT_NEAR((*eta)(5), 7.0 - 2.0 * M_PI, 1e-12);
}

TEST(Setpoint, BadInputIsRefusedNamingTheFieldAndValue) {
  const struct {
    const char* text;
    const char* says;
  } cases[] = {
      {"1,2,3", "3 values, expected six"},
      {"1,2,3,0,0,0,9", "more than six"},
      {"1,2,x,0,0,0", "z = 'x': not a number"},
      {"1,2,,0,0,0", "z = '': not a number"},
      {"nan,0,0,0,0,0", "x = nan: not finite"},
      {"0,inf,0,0,0,0", "y = inf: not finite"},
      {"51,0,0,0,0,0", "x = 51 m is outside the operating box [-50, 50]"},
      {"0,0,-2,0,0,0", "z = -2 m is outside the operating box [-1, 100]"},
      {"0,0,0,0.6,0,0", "phi = 0.6 rad exceeds the tilt limit 0.5"},
      {"0,0,0,0,-0.7,0", "theta = -0.7 rad exceeds the tilt limit 0.5"},
  };
  for (const auto& c : cases) {
    std::string why;
    EXPECT_FALSE(parseSetpoint(c.text, spec(), &why).has_value()) << c.text;
    EXPECT_NE(why.find(c.says), std::string::npos) << c.text << ": " << why;
  }
}

TEST(Setpoint, TheVehicleAppliesTheSameChecksToWhatArrives) {
  model::Vec6 eta;
  eta << 0, 0, 0, 0, 0, std::nan("");
  std::string why;
  EXPECT_FALSE(checkSetpoint(&eta, spec(), &why));
  EXPECT_NE(why.find("psi"), std::string::npos) << why;
  eta << 0, 0, 200, 0, 0, 0;
  EXPECT_FALSE(checkSetpoint(&eta, spec(), &why));
  eta << 0, 0, 5, 0, 0, -4.0;
  EXPECT_TRUE(checkSetpoint(&eta, spec(), &why));
  EXPECT_NEAR(eta(5), -4.0 + 2.0 * M_PI, 1e-12);
}

TEST(Setpoint, TheLastOneIsHeldWhenStaleOrItsPublisherIsGone) {
  EXPECT_FALSE(holdingLastSetpoint(false, 100.0, false, 5.0));  // the configured one: never "held"
  EXPECT_FALSE(holdingLastSetpoint(true, 1.0, true, 5.0));
  EXPECT_TRUE(holdingLastSetpoint(true, 5.1, true, 5.0));
  EXPECT_TRUE(holdingLastSetpoint(true, 0.1, false, 5.0));
}

TEST(Telemetry, EveryFifthStateAtTenHertz) {
  int sent = 0;
  for (long long k = 0; k < 500; ++k) sent += isTelemetryStep(k, 0.02, 10.0) ? 1 : 0;
  EXPECT_EQ(sent, 100);
  EXPECT_TRUE(isTelemetryStep(0, 0.02, 10.0));
  EXPECT_FALSE(isTelemetryStep(1, 0.02, 10.0));
  EXPECT_TRUE(isTelemetryStep(7, 0.02, 50.0));   // full rate
  EXPECT_TRUE(isTelemetryStep(3, 0.02, 100.0));  // above the sample rate: every state
}

}  // namespace
}  // namespace holdfast::ops
