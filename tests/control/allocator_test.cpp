#include "common/control/allocator.h"

#include <gtest/gtest.h>

#include <vector>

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

using Action = CommandWatchdog::Action;

TEST(CommandWatchdog, RealTimeZeroThrustExactlyOneTimeoutAfterTheLastCommand) {
  CommandWatchdog w(milliseconds(60), 3, /*lockstep=*/false);
  const auto t0 = std::chrono::steady_clock::time_point{} + std::chrono::hours(1);
  long long step = -1;
  // Before any state there is nothing to answer.
  EXPECT_EQ(w.due(t0 + milliseconds(500), true, &step), Action::kWait);
  // Start of a run: the first state, the first command 5 ms later.
  w.onState(0, t0);
  EXPECT_EQ(w.due(t0 + milliseconds(60), true, &step), Action::kWait);
  w.onCommand(0, t0 + milliseconds(5));
  w.answered(0);
  // Real time: states every 20 ms, the controller gone after step 0. Its
  // liveliness is not what counts in real time: the clock is.
  for (int k = 1; k <= 3; ++k) w.onState(k, t0 + milliseconds(20 * k));
  EXPECT_EQ(w.due(t0 + milliseconds(65), false, &step), Action::kWait);  // 60 ms after the command: not yet
  ASSERT_EQ(w.due(t0 + milliseconds(66), true, &step), Action::kZero);   // three periods later: zero
  EXPECT_EQ(step, 3);
  w.answered(3);
  EXPECT_EQ(w.due(t0 + milliseconds(67), true, &step), Action::kWait);
  // ...and for every later state while the controller stays silent.
  w.onState(4, t0 + milliseconds(80));
  EXPECT_EQ(w.due(t0 + milliseconds(80), true, &step), Action::kZero);
  EXPECT_EQ(step, 4);
}

TEST(CommandWatchdog, RealTimeBeforeAnyCommandCountsFromTheFirstState) {
  CommandWatchdog w(milliseconds(60), 3, false);
  const auto t0 = std::chrono::steady_clock::time_point{} + std::chrono::hours(1);
  long long step = -1;
  w.onState(0, t0);
  EXPECT_EQ(w.due(t0 + milliseconds(60), true, &step), Action::kWait);
  EXPECT_EQ(w.due(t0 + milliseconds(61), true, &step), Action::kZero);
}

TEST(CommandWatchdog, LockstepNeverLooksAtTheClockWhileTheControllerIsAlive) {
  CommandWatchdog w(milliseconds(60), 3, /*lockstep=*/true);
  const auto t0 = std::chrono::steady_clock::time_point{} + std::chrono::hours(1);
  long long step = -1;
  w.onState(0, t0);
  w.onCommand(0, t0 + milliseconds(1));
  w.answered(0);
  // A step that takes an hour on a loaded machine is still waited for.
  w.onState(1, t0 + milliseconds(200));
  EXPECT_EQ(w.due(t0 + std::chrono::hours(1), /*controller_alive=*/true, &step), Action::kWait);
  EXPECT_EQ(w.due(t0, true, &step), Action::kWait);
}

TEST(CommandWatchdog, LockstepHoldsForTheTimeoutsPeriodsThenZeroOnceTheControllerIsGone) {
  CommandWatchdog w(milliseconds(60), 3, true);
  const auto t = std::chrono::steady_clock::time_point{};
  long long step = -1;
  for (int k = 0; k <= 10; ++k) {
    w.onState(k, t);
    w.onCommand(k, t);
    w.answered(k);
  }
  // The controller dies after answering step 10; the same answers whatever
  // the clock says (t, or a day later).
  std::vector<Action> got;
  for (int k = 11; k <= 15; ++k) {
    w.onState(k, t);
    EXPECT_EQ(w.due(t, /*controller_alive=*/true, &step), Action::kWait) << k;
    const Action a = w.due(t + std::chrono::hours(24), false, &step);
    EXPECT_EQ(step, k);
    got.push_back(a);
    w.answered(k);
  }
  // Steps 11 and 12: the last command held (two periods); 13 on: zero, the
  // third period without a command, as 60 ms is in real time.
  EXPECT_EQ(got, (std::vector<Action>{Action::kHold, Action::kHold, Action::kZero, Action::kZero, Action::kZero}));
  // The controller is back: its command for 16 answers 16, and a later
  // outage counts from it again.
  w.onState(16, t);
  EXPECT_EQ(w.due(t, true, &step), Action::kWait);
  w.onCommand(16, t);
  w.answered(16);
  w.onState(17, t);
  EXPECT_EQ(w.due(t, false, &step), Action::kHold);
}

TEST(CommandWatchdog, LockstepBeforeAnyCommandAControllerThatIsGoneGivesZeroThrust) {
  CommandWatchdog w(milliseconds(60), 3, true);
  long long step = -1;
  w.onState(0, {});
  EXPECT_EQ(w.due({}, true, &step), Action::kWait);
  EXPECT_EQ(w.due({}, false, &step), Action::kZero);  // nothing to hold
}

TEST(CommandWatchdog, AFreshCommandKeepsItQuiet) {
  for (const bool lockstep : {false, true}) {
    CommandWatchdog w(milliseconds(60), 3, lockstep);
    const auto t0 = std::chrono::steady_clock::time_point{} + std::chrono::hours(1);
    long long step = -1;
    for (int k = 0; k < 100; ++k) {
      const auto t = t0 + milliseconds(20 * k);
      w.onState(k, t);
      w.onCommand(k, t + milliseconds(1));
      w.answered(k);
      EXPECT_EQ(w.due(t + milliseconds(19), lockstep, &step), Action::kWait) << k;
    }
  }
}

TEST(Allocator, HoldRepeatsTheLastOutput) {
  Allocator a(sasuv6());
  const ActuatorOutput first = a.apply(CommandMode::kThrust, ThrustVec::Constant(6, 2.0), Vec6::Zero());
  const ActuatorOutput held = a.hold();
  EXPECT_EQ(held.u, first.u);
  EXPECT_FALSE(held.timed_out);
  EXPECT_EQ(a.last(), first.u);
}

}  // namespace
}  // namespace holdfast::control
