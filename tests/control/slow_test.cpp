// Slow closed-loop tests (ctest label slow): real deadlines, long runs.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "tests/support/runs.h"

namespace holdfast {
namespace {

TEST(Watchdog, AtHorizonTwentyTheFallbackCarriesTheVehicleThroughTheTransient) {
  // N = 20 misses the 10 ms deadline in the transient on this machine; make
  // that certain (an injected delay in the solver path for the first 4 s)
  // and show the secondary law carrying the vehicle until the solver is back.
  config::RunOverrides o = testing::overrides("lbmpc", "3,-2,2,0,0,1.0", 25.0, /*deadline_ms=*/10.0);
  o.horizon = 20;
  sim::RunHooks hooks;
  hooks.solve_hook = [](long long step) {
    if (step < 200) std::this_thread::sleep_for(std::chrono::milliseconds(15));
  };
  const sim::RunResult r = sim::runClosedLoop(testing::setupFor(o), hooks);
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

}  // namespace
}  // namespace holdfast
