#include "common/control/allocator.h"

#include <gtest/gtest.h>

#include "common/config/setup.h"
#include "tests/support/runs.h"

namespace holdfast::control {
namespace {

AllocatorOptions sasuv6() {
  const config::LoadedConfig lc = config::loadConfig(holdfast::testing::sourcePath("deploy/config/sasuv6.pbtxt"));
  const config::Actuators a = config::actuators(lc.merged);
  return AllocatorOptions{a.allocation, a.max_thrust_n, a.slew_rate_n_per_s, 0.02};
}

TEST(Allocator, ClipsToTheThrustLimit) {
  Allocator a(sasuv6());
  ThrustVec u = ThrustVec::Constant(6, 3.0);
  u(2) = 50.0;
  for (int k = 0; k < 20; ++k) a.apply(CommandMode::kThrust, u, Vec6::Zero());  // past the slew limit
  const ActuatorOutput out = a.apply(CommandMode::kThrust, u, Vec6::Zero());
  EXPECT_EQ(out.u(2), 8.0);
  EXPECT_TRUE(out.saturated[2]);
  EXPECT_FALSE(out.saturated[0]);
}

TEST(Allocator, LimitsTheSlewRate) {
  const AllocatorOptions o = sasuv6();
  Allocator a(o);
  const ActuatorOutput out = a.apply(CommandMode::kThrust, ThrustVec::Constant(6, 8.0), Vec6::Zero());
  EXPECT_NEAR(out.u(0), o.slew_rate_n_per_s * o.sample_period_s, 1e-12);
}

TEST(Allocator, TimeoutCommandsZeroAtOnce) {
  Allocator a(sasuv6());
  for (int k = 0; k < 10; ++k) a.apply(CommandMode::kThrust, ThrustVec::Constant(6, 5.0), Vec6::Zero());
  const ActuatorOutput out = a.timeout();
  EXPECT_TRUE(out.timed_out);
  EXPECT_EQ(out.u.norm(), 0.0);
  // ...and the next command slews from zero, not from the 5 N before: -8 N
  // is one slew step (8 N) from zero but would be clipped to -3 N from 5 N.
  const ActuatorOutput next = a.apply(CommandMode::kThrust, ThrustVec::Constant(6, -8.0), Vec6::Zero());
  EXPECT_EQ(next.u(0), -8.0);
}

TEST(Allocator, WrenchGoesThroughABoundedAllocationThatSkipsFailedThrusters) {
  Allocator a(sasuv6());
  a.failThruster(4);
  Vec6 tau = Vec6::Zero();
  tau(0) = 3.0;
  tau(2) = 1.0;
  ActuatorOutput out;
  for (int k = 0; k < 5; ++k) out = a.apply(CommandMode::kWrench, ThrustVec(), tau);
  EXPECT_EQ(out.u(4), 0.0);
  EXPECT_NEAR(out.u(0) + out.u(1), 3.0, 1e-6);
  EXPECT_FALSE(a.health()[4]);
}

TEST(Allocator, RejectsANonFiniteCommandWithZeroThrust) {
  Allocator a(sasuv6());
  ThrustVec u = ThrustVec::Zero(6);
  u(1) = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(a.apply(CommandMode::kThrust, u, Vec6::Zero()).timed_out);
}

}  // namespace
}  // namespace holdfast::control

namespace holdfast::control {
namespace {

using std::chrono::milliseconds;

TEST(CommandWatchdog, RealTimeZeroThrustExactlyOneTimeoutAfterTheLastCommand) {
  CommandWatchdog w(milliseconds(60), /*lockstep=*/false);
  const auto t0 = std::chrono::steady_clock::time_point{} + std::chrono::hours(1);
  long long step = -1;
  // Before any state there is nothing to answer.
  EXPECT_FALSE(w.expired(t0 + milliseconds(500), &step));
  // Start of a run: the first state, the first command 5 ms later.
  w.onState(0, t0);
  EXPECT_FALSE(w.expired(t0 + milliseconds(60), &step));
  w.onCommand(t0 + milliseconds(5));
  w.answered(0);
  // Real time: states every 20 ms, the controller gone after step 0.
  for (int k = 1; k <= 3; ++k) w.onState(k, t0 + milliseconds(20 * k));
  EXPECT_FALSE(w.expired(t0 + milliseconds(65), &step));  // 60 ms after the command: not yet
  ASSERT_TRUE(w.expired(t0 + milliseconds(66), &step));   // three periods later: zero
  EXPECT_EQ(step, 3);
  w.answered(3);
  EXPECT_FALSE(w.expired(t0 + milliseconds(67), &step));
  // ...and for every later state while the controller stays silent.
  w.onState(4, t0 + milliseconds(80));
  EXPECT_TRUE(w.expired(t0 + milliseconds(80), &step));
  EXPECT_EQ(step, 4);
}

TEST(CommandWatchdog, LockstepCountsFromTheStateItWaitsFor) {
  CommandWatchdog w(milliseconds(60), /*lockstep=*/true);
  const auto t0 = std::chrono::steady_clock::time_point{} + std::chrono::hours(1);
  long long step = -1;
  w.onState(0, t0);
  w.onCommand(t0 + milliseconds(1));
  w.answered(0);
  // The plant took 200 ms for its step (a busy machine): not a dead controller.
  w.onState(1, t0 + milliseconds(200));
  EXPECT_FALSE(w.expired(t0 + milliseconds(201), &step));
  EXPECT_FALSE(w.expired(t0 + milliseconds(260), &step));
  EXPECT_TRUE(w.expired(t0 + milliseconds(261), &step));
  EXPECT_EQ(step, 1);
}

TEST(CommandWatchdog, AFreshCommandKeepsItQuiet) {
  CommandWatchdog w(milliseconds(60), true);
  const auto t0 = std::chrono::steady_clock::time_point{} + std::chrono::hours(1);
  long long step = -1;
  for (int k = 0; k < 100; ++k) {
    const auto t = t0 + milliseconds(20 * k);
    w.onState(k, t);
    w.onCommand(t + milliseconds(1));
    w.answered(k);
    EXPECT_FALSE(w.expired(t + milliseconds(19), &step)) << k;
  }
}

}  // namespace
}  // namespace holdfast::control
