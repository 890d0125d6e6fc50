// Each law on a short closed loop, on the real plant and profiles.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/runs.h"

namespace holdfast {
namespace {

using testing::overrides;
using testing::setupFor;

class EachLaw : public ::testing::TestWithParam<const char*> {};

TEST_P(EachLaw, ConvergesFromASmallOffsetWithinTheThrustLimits) {
  const sim::RunSetup setup = setupFor(overrides(GetParam(), "0.5,-0.4,0.3,0.05,-0.05,0.4", 12.0));
  const sim::RunResult r = sim::runClosedLoop(setup);
  ASSERT_FALSE(r.plant_failed) << r.plant_error;
  ASSERT_TRUE(r.metrics.settle_time_s.has_value()) << GetParam() << " did not settle; final error "
                                                   << r.metrics.final_pos_err_m;
  EXPECT_LT(*r.metrics.settle_time_s, 10.0) << GetParam();
  EXPECT_LT(r.metrics.final_pos_err_m, 0.05) << GetParam();
  EXPECT_LE(r.metrics.max_abs_u, 8.0) << GetParam();
  for (const auto& s : r.steps) ASSERT_LE(s.u_applied.cwiseAbs().maxCoeff(), 8.0);
  EXPECT_EQ(r.metrics.deadline_misses, 0);
}

INSTANTIATE_TEST_SUITE_P(Laws, EachLaw, ::testing::Values("pd", "pid", "mpc", "lmpc", "lbmpc"));

class AngleWrap : public ::testing::TestWithParam<const char*> {};

TEST_P(AngleWrap, YawFromThreeToMinusThreeTurnsTheShortWay) {
  config::RunOverrides o = overrides(GetParam(), "0,0,0,0,0,3.0", 6.0);
  o.setpoint = "0,0,0,0,0,-3.0";
  const sim::RunResult r = sim::runClosedLoop(setupFor(o));
  ASSERT_TRUE(r.metrics.settle_time_s.has_value()) << GetParam();
  // The short way is through pi (0.283 rad); the long way would pass 0.
  for (const auto& s : r.steps) {
    ASSERT_GT(std::abs(model::wrapAngle(s.x(5))), 2.5) << GetParam() << " at t = " << s.t << ": psi = " << s.x(5);
  }
  EXPECT_NEAR(model::wrapAngle(r.final_state(5) + 3.0), 0.0, 0.05);
}

INSTANTIATE_TEST_SUITE_P(Laws, AngleWrap, ::testing::Values("pd", "pid", "mpc", "lmpc", "lbmpc"));

TEST(Lbmpc, EveryAppliedOptimiserMoveSatisfiesTheContractionConstraint) {
  const sim::RunSetup setup = setupFor(overrides("lbmpc", "2,-1,1,0,0,0.8", 8.0));
  const sim::RunResult r = sim::runClosedLoop(setup);
  long long checked = 0;
  for (const auto& s : r.steps) {
    if (s.law != control::ActiveLaw::kOptimizer || s.x.tail<6>().norm() == 0.0) continue;
    // (18) as written: Wdot(omega) - Wdot(u0) >= 0 (to rounding).
    ASSERT_GE(s.contraction_margin, -1e-9) << "step " << s.step;
    ++checked;
  }
  EXPECT_GT(checked, 300);
}

TEST(Lbmpc, SettlesTheHeavyScenarioWithinTheThrustLimits) {
  config::RunOverrides o;
  o.controller = "lbmpc";
  o.scenario = "heavy";
  o.duration_s = 20.0;
  o.deadline_ms = 0.0;
  const sim::RunResult r = sim::runClosedLoop(setupFor(o));
  ASSERT_TRUE(r.metrics.settle_time_s.has_value());
  EXPECT_LE(r.metrics.max_abs_u, 8.0);
}

}  // namespace
}  // namespace holdfast
