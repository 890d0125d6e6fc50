// Slow closed-loop tests (ctest label slow): real deadlines, long runs.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "tests/support/runs.h"

namespace holdfast {
namespace {

TEST(Watchdog, AtHorizonTwentyTheFallbackCarriesTheVehicleThroughTheTransient) {
  // The real-time watchdog (wall clock): N = 20 misses the 10 ms deadline in
  // the transient on this machine; make that certain (an injected delay in
  // the solver path for the first 4 s) and show the secondary law carrying
  // the vehicle until the solver is back.
  config::RunOverrides o = testing::overrides("lbmpc", "3,-2,2,0,0,1.0", 25.0, /*deadline_ms=*/10.0);
  o.horizon = 20;
  sim::RunSetup setup = testing::setupFor(o);
  setup.controller.deadline_clock = control::DeadlineClock::kWall;
  sim::RunHooks hooks;
  hooks.solve_hook = [](long long step) {
    if (step < 200) std::this_thread::sleep_for(std::chrono::milliseconds(15));
  };
  const sim::RunResult r = sim::runClosedLoop(setup, hooks);
  long long missed_early = 0;
  for (const auto& s : r.steps) {
    if (s.step < 200) {
      ASSERT_NE(s.law, control::ActiveLaw::kOptimizer) << "a late solve was applied at step " << s.step;
      if (s.status == control::StepStatus::kDeadlineMissed) ++missed_early;
    }
    ASSERT_LE(s.u_applied.cwiseAbs().maxCoeff(), 8.0);
  }
  EXPECT_EQ(missed_early, 200);
  ASSERT_TRUE(r.metrics.settle_time_s.has_value()) << "final error " << r.metrics.final_pos_err_m;
}

TEST(ModelledDeadline, AtHorizonTwentyTinySolverFallsBackEveryStepAndStillSettles) {
  // Lockstep with TinySolver's dense step and its cubic solve-time model
  // (solver "tiny", modelled_size_exponent 3): 21 iterations of a
  // 120-variable problem are modelled at about 60 ms, far over the 10 ms
  // deadline, as that solver is on this machine in real time
  // (bench/results.md, BM_LbmpcSolveTiny*): every step is the secondary
  // law's, the same in every run, and the vehicle settles on it. (The
  // shipped Riccati step is modelled linear in N: 3.8 ms at N = 20.)
  config::RunOverrides o = testing::overrides("lbmpc", "3,-2,2,0,0,1.0", 25.0, /*deadline_ms=*/10.0);
  o.horizon = 20;
  config::LoadedConfig lc = config::loadForRun(testing::sourcePath("deploy/config/sasuv6.pbtxt"), "", o);
  lc.merged.mutable_control()->mutable_mpc()->set_solver("tiny");
  lc.merged.mutable_control()->mutable_mpc()->set_modelled_size_exponent(3);
  config::validate(lc);
  const sim::RunResult r = sim::runClosedLoop(sim::makeRunSetup(lc.merged));
  for (const auto& s : r.steps) {
    ASSERT_EQ(s.status, control::StepStatus::kDeadlineMissed) << s.step;
    ASSERT_EQ(s.law, control::ActiveLaw::kSecondary) << s.step;
  }
  EXPECT_EQ(r.metrics.deadline_misses, static_cast<long long>(r.steps.size()));
  ASSERT_TRUE(r.metrics.settle_time_s.has_value()) << "final error " << r.metrics.final_pos_err_m;
}

}  // namespace
}  // namespace holdfast
