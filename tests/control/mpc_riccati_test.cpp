// The Riccati solver (issue #14) against TinySolver on the same problem: the
// same Levenberg-Marquardt iterates, so the same plan, cost, iterations and
// termination, at every horizon, with and without the thruster lag, for
// both terminal costs and with several RK4 steps a stage; and the closed
// loop it gives. (TinySolver integrates every trial and linearisation anew:
// the Riccati solver's refusals without a rollout and its linearisations
// from the accepted trial's record are checked against that here.)
#include <gtest/gtest.h>

#include <cmath>

#include "common/config/loader.h"
#include "common/model/allocation.h"
#include "tests/support/runs.h"

namespace holdfast {
namespace {

using control::ThrustVec;
using model::State;
using model::Vec6;

struct Case {
  int horizon;
  bool lag;
  const char* terminal;
  int substeps = 1;  // > 1: the rollout's records of several RK4 steps a stage
};

class RiccatiStep : public ::testing::TestWithParam<Case> {};

TEST_P(RiccatiStep, TakesTheSameIteratesAsTinySolver) {
  const Case c = GetParam();
  config::RunOverrides o = testing::overrides("lbmpc", "1,1,1,0,0,0", 1.0);
  o.horizon = c.horizon;
  config::LoadedConfig lc = config::loadForRun(testing::sourcePath("deploy/config/sasuv6.pbtxt"), "", o);
  lc.merged.mutable_control()->mutable_mpc()->set_terminal_cost(c.terminal);
  const control::ControllerOptions co = config::controllerOptions(lc.merged);
  control::MpcOptions mo = co.mpc;
  if (c.lag) mo.thruster_time_constant_s = 0.15;
  mo.substeps = c.substeps;
  testing::TransientProblem p = testing::transientProblem(co, c.horizon);
  control::MpcInput& in = p.in;
  const std::vector<double>& warm = p.warm;
  if (c.lag) in.thrust_now = ThrustVec::Constant(6, 1.5);
  control::MpcSummary sum[2];
  std::vector<double> plan[2];
  for (int b = 0; b < 2; ++b) {
    mo.backend = b == 0 ? control::SolverBackend::kTiny : control::SolverBackend::kRiccati;
    control::Mpc mpc(co.model, 6, mo);
    mpc.setPlan(warm);
    sum[b] = mpc.solve(in, nullptr);
    plan[b] = mpc.plan();
    ASSERT_TRUE(sum[b].usable) << b << ": " << sum[b].termination;
  }
  EXPECT_GT(sum[0].iterations, 2) << "the case must exercise the iteration";
  EXPECT_EQ(sum[1].iterations, sum[0].iterations);
  EXPECT_STREQ(sum[1].termination, sum[0].termination);
  EXPECT_NEAR(sum[1].initial_cost, sum[0].initial_cost, 1e-12 * (1.0 + sum[0].initial_cost));
  EXPECT_NEAR(sum[1].cost, sum[0].cost, 1e-7 * (1.0 + sum[0].cost));
  double worst = 0.0;
  for (size_t i = 0; i < plan[0].size(); ++i) worst = std::max(worst, std::abs(plan[1][i] - plan[0][i]));
  EXPECT_LT(worst, 1e-6) << "largest difference of a planned thrust, N";
}

INSTANTIATE_TEST_SUITE_P(Horizons, RiccatiStep,
                         ::testing::Values(Case{5, false, "secondary_law"}, Case{5, true, "secondary_law"},
                                           Case{5, false, "diagonal"}, Case{20, false, "secondary_law"},
                                           Case{20, true, "diagonal"}, Case{40, true, "secondary_law"},
                                           Case{5, true, "secondary_law", 3}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           return "N" + std::to_string(i.param.horizon) + (i.param.lag ? "_lag_" : "_") +
                                  i.param.terminal +
                                  (i.param.substeps > 1 ? "_substeps" + std::to_string(i.param.substeps) : "");
                         });

// At the iteration cap the Riccati solver does not linearise at the last
// accepted plan (TinySolver does, and then stops: issue #14). The plan, the
// cost, the iterations and the termination stay TinySolver's.
TEST(RiccatiStep, StopsAtTheIterationCapWithTinySolversPlan) {
  config::RunOverrides o = testing::overrides("lbmpc", "1,1,1,0,0,0", 1.0);
  const config::LoadedConfig lc = config::loadForRun(testing::sourcePath("deploy/config/sasuv6.pbtxt"), "", o);
  const control::ControllerOptions co = config::controllerOptions(lc.merged);
  testing::TransientProblem p = testing::transientProblem(co, 5);
  int exercised = 0;
  int accepted_before = -1;
  for (int cap = 7; cap <= 20; ++cap) {  // its first seven steps are refused
    control::MpcOptions mo = co.mpc;
    mo.max_iterations = cap;
    control::MpcSummary sum[2];
    std::vector<double> plan[2];
    for (int b = 0; b < 2; ++b) {
      mo.backend = b == 0 ? control::SolverBackend::kTiny : control::SolverBackend::kRiccati;
      control::Mpc mpc(co.model, 6, mo);
      mpc.setPlan(p.warm);
      sum[b] = mpc.solve(p.in, nullptr);
      plan[b] = mpc.plan();
      ASSERT_TRUE(sum[b].usable) << "cap " << cap << ", backend " << b;
    }
    ASSERT_STREQ(sum[1].termination, "NO_CONVERGENCE") << "cap " << cap << ": the case must reach the cap";
    EXPECT_STREQ(sum[1].termination, sum[0].termination) << "cap " << cap;
    EXPECT_EQ(sum[1].iterations, sum[0].iterations) << "cap " << cap;
    EXPECT_NEAR(sum[1].cost, sum[0].cost, 1e-7 * (1.0 + sum[0].cost)) << "cap " << cap;
    double worst = 0.0;
    for (size_t i = 0; i < plan[0].size(); ++i) worst = std::max(worst, std::abs(plan[1][i] - plan[0][i]));
    EXPECT_LT(worst, 1e-6) << "cap " << cap << ": largest difference of a planned thrust, N";
    // The cap's last step was accepted (one more than with a cap one lower):
    // the case skips the linearisation.
    if (accepted_before >= 0 && sum[1].accepted_steps == accepted_before + 1) ++exercised;
    accepted_before = sum[1].accepted_steps;
  }
  EXPECT_GE(exercised, 5) << "caps whose last step was accepted";
}

TEST(RiccatiStep, AnAbortEndsTheSolveUnusable) {
  config::RunOverrides o = testing::overrides("lbmpc", "1,1,1,0,0,0", 1.0);
  const config::LoadedConfig lc = config::loadForRun(testing::sourcePath("deploy/config/sasuv6.pbtxt"), "", o);
  control::ControllerOptions co = config::controllerOptions(lc.merged);
  co.mpc.backend = control::SolverBackend::kRiccati;
  control::Mpc mpc(co.model, 6, co.mpc);
  control::MpcInput in;
  in.x0(0) = 1.0;
  in.s = co.s;
  in.lower = ThrustVec::Constant(6, -8.0);
  in.upper = ThrustVec::Constant(6, 8.0);
  in.u_omega = ThrustVec::Zero(6);
  std::atomic<bool> abort{true};
  const control::MpcSummary s = mpc.solve(in, &abort);
  EXPECT_TRUE(s.aborted);
  EXPECT_FALSE(s.usable);
}

// The closed loop a user sees: the default job's settling and IAE, on the
// realistic sensors and T200 thrusters (the lag in the plan) and on ideal ones.
TEST(RiccatiStep, TheClosedLoopIsTheSameAsTinySolvers) {
  for (const bool ideal : {true, false}) {
    const testing::LoopFigures a = testing::closedLoopWithSolver("tiny", ideal);
    const testing::LoopFigures b = testing::closedLoopWithSolver("riccati", ideal);
    std::printf("%s: settle %.2f / %.2f s, IAE %.9g / %.9g (tiny / riccati)\n", ideal ? "ideal" : "realistic",
                a.settle_s, b.settle_s, a.iae, b.iae);
    EXPECT_NEAR(b.settle_s, a.settle_s, 0.01 * a.settle_s);
    EXPECT_NEAR(b.iae, a.iae, 0.01 * a.iae);
  }
}

TEST(RiccatiStep, NeedsPenaltyBoundsAndAnalyticDerivatives) {
  for (const std::string solver : {"riccati", "riccati_qp"}) {
  for (const char* field : {"bound_handling", "derivatives"}) {
    config::RunOverrides o = testing::overrides("lbmpc", "1,1,1,0,0,0", 1.0);
    config::LoadedConfig lc = config::loadForRun(testing::sourcePath("deploy/config/sasuv6.pbtxt"), "", o);
    auto* m = lc.merged.mutable_control()->mutable_mpc();
    m->set_solver(solver);
    if (std::string(field) == "bound_handling") {
      m->set_bound_handling("saturation");
    } else {
      m->set_derivatives("autodiff");
    }
    try {
      config::validate(lc);
      ADD_FAILURE() << field << ": accepted";
    } catch (const config::ConfigError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(std::string("control.mpc.") + field), std::string::npos) << what;
      EXPECT_NE(what.find("\"" + solver + "\""), std::string::npos) << what;
    }
  }
  }
}

}  // namespace
}  // namespace holdfast
