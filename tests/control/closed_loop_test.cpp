// Each law on a short closed loop, on the real plant and profiles.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "common/model/allocation.h"

#include "tests/support/runs.h"

namespace holdfast {
using control::ThrustVec;
using model::State;
using model::Vec6;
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
    // (18) as written, Wdot(omega) - Wdot(u0) >= 0, relaxed by the configured
    // tolerance (E17; the per-axis rows sum to at most that).
    ASSERT_GE(s.contraction_margin, -setup.controller.mpc.contraction_tolerance_w - 1e-9) << "step " << s.step;
    ++checked;
  }
  EXPECT_GT(checked, 300);
}

// Sum of |u(k) - u(k-1)| over all thrusters, after t0: the thrust a propeller
// is asked to swing through. A two-sample limit cycle shows up here first.
double thrustVariationAfter(const sim::RunResult& r, double t0) {
  double tv = 0.0;
  for (size_t k = 1; k < r.steps.size(); ++k) {
    if (r.steps[k].t > t0) tv += (r.steps[k].u_cmd - r.steps[k - 1].u_cmd).cwiseAbs().sum();
  }
  return tv;
}

TEST(Lbmpc, PerAxisContractionDoesNotChatterWhereThePrintedFormDoes) {
  // Paper E17: with (18) as one scalar inequality the first move chatters
  // between two thrust patterns near rest (a two-sample limit cycle in yaw
  // rate); one inequality per axis does not. Nominal scenario, 10 s.
  sim::RunSetup per_axis = setupFor(overrides("lbmpc", "5,5,5,0,0,-1.5707963267948966", 10.0));
  ASSERT_EQ(per_axis.controller.mpc.contraction_form, control::ContractionForm::kPerAxis);
  sim::RunSetup printed = per_axis;
  printed.controller.mpc.contraction_form = control::ContractionForm::kScalar;
  printed.controller.mpc.contraction_tolerance_w = 0.0;
  const sim::RunResult a = sim::runClosedLoop(per_axis);
  const sim::RunResult b = sim::runClosedLoop(printed);
  ASSERT_TRUE(a.metrics.settle_time_s.has_value());
  ASSERT_TRUE(b.metrics.settle_time_s.has_value());
  const double tv_a = thrustVariationAfter(a, 3.0), tv_b = thrustVariationAfter(b, 3.0);
  // Measured: 59 N per axis, 914 N as printed (docs/paper-errata.md E17).
  EXPECT_LT(tv_a, 200.0);
  EXPECT_GT(tv_b, 3.0 * tv_a);
  // Not bought with a slower settle: within 0.5 s of the printed form.
  EXPECT_LT(*a.metrics.settle_time_s, *b.metrics.settle_time_s + 0.5);
}

TEST(Lbmpc, TheConvergedOptimumOfThePrintedInputWeightChattersNearRest) {
  // Paper E18: at the printed Y = 1e-2 the exact optimum of the N = 5
  // problem chatters near rest, with or without (18); the shipped solve is
  // smooth only because it stops at 20 iterations. From Y = 0.3 on the
  // converged optimum is smooth too. Same run as the test above.
  const auto variation = [](const char* law, double y, int iterations) {
    sim::RunSetup s = setupFor(overrides(law, "5,5,5,0,0,-1.5707963267948966", 10.0));
    s.controller.mpc.input_weight = y;
    s.controller.mpc.max_iterations = iterations;
    const sim::RunResult r = sim::runClosedLoop(s);
    EXPECT_TRUE(r.metrics.settle_time_s.has_value()) << law << " Y " << y << " at " << iterations;
    return thrustVariationAfter(r, 3.0);
  };
  // Measured (docs/paper-errata.md E18): 53 N at the cap of 20, 250 N at 400;
  // plain MPC, no (18), 221 N at 400; Y = 1 at 400: 45 N.
  const double shipped = variation("lbmpc", 1e-2, 20);
  const double converged = variation("lbmpc", 1e-2, 400);
  EXPECT_LT(shipped, 100.0);
  EXPECT_GT(converged, 200.0);
  EXPECT_GT(variation("mpc", 1e-2, 400), 200.0);
  EXPECT_LT(variation("lbmpc", 1.0, 400), 100.0);
}

TEST(Lbmpc, SettlesTheHeavyScenarioWithinTheThrustLimits) {
  config::RunOverrides o;
  o.controller = "lbmpc";
  o.scenario = "heavy";
  o.duration_s = 20.0;
  o.deadline_ms = 0.0;
  o.sensors = "ideal";  // the law on the true state (navigation has its own tests)
  o.thrusters = "ideal";
  const sim::RunResult r = sim::runClosedLoop(setupFor(o));
  ASSERT_TRUE(r.metrics.settle_time_s.has_value());
  EXPECT_LE(r.metrics.max_abs_u, 8.0);
}

}  // namespace
}  // namespace holdfast

namespace holdfast {
namespace {

TEST(Mpc, AnalyticJacobianMatchesAutomaticDifferentiation) {
  for (const char* terminal : {"diagonal", "secondary_law"}) {
    config::RunOverrides o = testing::overrides("lbmpc", "1,1,1,0,0,0", 1.0);
    config::LoadedConfig lc = config::loadForRun(testing::sourcePath("deploy/config/sasuv6.pbtxt"), "", o);
    lc.merged.mutable_control()->mutable_mpc()->set_terminal_cost(terminal);
    const control::ControllerOptions co = config::controllerOptions(lc.merged);
    const testing::TransientProblem p = testing::transientProblem(co, co.mpc.horizon);
    const control::MpcInput& in = p.in;
    const std::vector<double>& plan = p.warm;
    Eigen::VectorXd r[2];
    Eigen::MatrixXd j[2];
    for (int d = 0; d < 2; ++d) {
      control::MpcOptions mo = co.mpc;
      mo.derivatives = d == 0 ? control::Derivatives::kAnalytic : control::Derivatives::kAutodiff;
      mo.backend = control::SolverBackend::kTiny;  // evaluate() is the dense function either way
      control::Mpc mpc(co.model, 6, mo);
      mpc.setPlan(plan);
      ASSERT_TRUE(mpc.evaluate(in, &r[d], &j[d])) << terminal;
    }
    EXPECT_LT((r[0] - r[1]).cwiseAbs().maxCoeff(), 1e-9) << terminal;
    EXPECT_LT((j[0] - j[1]).cwiseAbs().maxCoeff(), 1e-8 * (1.0 + j[1].cwiseAbs().maxCoeff())) << terminal;
    EXPECT_GT(j[0].cwiseAbs().maxCoeff(), 0.0);
  }
}

}  // namespace
}  // namespace holdfast
