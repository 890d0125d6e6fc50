// The vehicle-mode and failsafe state machine (common/ops/vehicle_mode.h):
// arming checks, E-stop latching, sequence numbers per source, failsafe
// timeouts, stacking and recovery. Pure: times are arguments.
#include "common/ops/vehicle_mode.h"

#include <gtest/gtest.h>

#include "tests/support/ops_command.h"

namespace holdfast::ops {
namespace {

ArmingInputs allGood() {
  ArmingInputs a;
  a.nav_healthy = a.nav_fresh = a.allocation_ok = a.config_ok = a.setpoint_in_box = true;
  return a;
}

Conditions none() { return Conditions{}; }
Conditions bad(Trigger t) {
  Conditions c;
  c.bad[static_cast<size_t>(t)] = true;
  return c;
}

TEST(VehicleMode, StartsDisarmedAtSeaAndArmedInTheOldSil) {
  EXPECT_EQ(ModeMachine(FailsafeSpec{}, false).mode(), VehicleMode::kDisarmed);
  EXPECT_FALSE(ModeMachine(FailsafeSpec{}, false).thrustAllowed());
  ModeMachine m(FailsafeSpec{}, true);
  EXPECT_EQ(m.mode(), VehicleMode::kArmed);
  EXPECT_TRUE(m.thrustAllowed());
  EXPECT_TRUE(m.takeArmed());  // the reference starts at the estimate
  EXPECT_FALSE(m.takeArmed());
}

TEST(VehicleMode, EachArmingCheckRefusesWithItsOwnField) {
  const struct {
    bool ArmingInputs::*flag;
    const char* field;
  } cases[] = {{&ArmingInputs::config_ok, "config"},
               {&ArmingInputs::nav_fresh, "navigation"},
               {&ArmingInputs::nav_healthy, "navigation"},
               {&ArmingInputs::allocation_ok, "thrusters"},
               {&ArmingInputs::setpoint_in_box, "setpoint"}};
  uint64_t seq = 1;
  for (const auto& c : cases) {
    ModeMachine m(FailsafeSpec{}, false);
    ArmingInputs in = allGood();
    in.*(c.flag) = false;
    const CommandResult r = m.command(cmd(CommandKind::kArm, seq++), in, 1.0);
    EXPECT_FALSE(r.applied) << c.field;
    EXPECT_EQ(r.refusal, Refusal::kArmingCheck);
    EXPECT_EQ(r.field, c.field);
    EXPECT_FALSE(r.reason.empty());
    EXPECT_EQ(m.mode(), VehicleMode::kDisarmed);
    const auto ev = m.takeEvents();
    ASSERT_EQ(ev.size(), 1u);
    EXPECT_EQ(ev[0].kind, "refusal");
    EXPECT_NE(ev[0].detail.find(c.field), std::string::npos) << ev[0].detail;
  }
}

TEST(VehicleMode, ArmDisarmAndTheArmingEdge) {
  ModeMachine m(FailsafeSpec{}, false);
  EXPECT_TRUE(m.command(cmd(CommandKind::kArm, 1), allGood(), 1.0).applied);
  EXPECT_EQ(m.mode(), VehicleMode::kArmed);
  EXPECT_TRUE(m.takeArmed());
  // Arming when armed is applied and changes nothing (no second edge).
  EXPECT_TRUE(m.command(cmd(CommandKind::kArm, 2), allGood(), 1.5).applied);
  EXPECT_FALSE(m.takeArmed());
  EXPECT_TRUE(m.command(cmd(CommandKind::kDisarm, 3), allGood(), 2.0).applied);
  EXPECT_EQ(m.mode(), VehicleMode::kDisarmed);
  EXPECT_FALSE(m.thrustAllowed());
  const auto ev = m.takeEvents();
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[0].detail, "ARMED (arm from holdfast-operator)");
  EXPECT_EQ(ev[1].detail, "DISARMED (disarm from holdfast-operator)");
}

TEST(VehicleMode, EstopLatchesIsNeverRefusedAndResetLeavesItDisarmed) {
  ModeMachine m(FailsafeSpec{}, true);
  EXPECT_TRUE(m.command(cmd(CommandKind::kEstop, 5), allGood(), 1.0).applied);
  EXPECT_EQ(m.mode(), VehicleMode::kEstop);
  EXPECT_FALSE(m.thrustAllowed());
  // Repeated, stale, from anyone: applied, and still ESTOP.
  EXPECT_TRUE(m.command(cmd(CommandKind::kEstop, 5), allGood(), 1.1).applied);
  EXPECT_TRUE(m.command(cmd(CommandKind::kEstop, 1), allGood(), 1.2).applied);
  EXPECT_TRUE(m.command(cmd(CommandKind::kEstop, 0, "holdfast-sil", 9), allGood(), 1.3).applied);
  // Neither arm nor disarm leaves it; failsafes do not either.
  EXPECT_EQ(m.command(cmd(CommandKind::kArm, 6), allGood(), 2.0).refusal, Refusal::kEstopLatched);
  EXPECT_EQ(m.command(cmd(CommandKind::kDisarm, 7), allGood(), 2.1).refusal, Refusal::kEstopLatched);
  m.update(bad(Trigger::kLeak), 2.2);
  EXPECT_EQ(m.mode(), VehicleMode::kEstop);
  EXPECT_TRUE(m.command(cmd(CommandKind::kReset, 8), allGood(), 3.0).applied);
  EXPECT_EQ(m.mode(), VehicleMode::kDisarmed);
  EXPECT_FALSE(m.thrustAllowed());
  EXPECT_EQ(m.command(cmd(CommandKind::kReset, 9), allGood(), 3.1).refusal, Refusal::kNotInEstop);
  EXPECT_TRUE(m.command(cmd(CommandKind::kArm, 10), allGood(), 4.0).applied);
}

TEST(VehicleMode, AStaleOrRepeatedSequenceIsRefusedPerSource) {
  ModeMachine m(FailsafeSpec{}, false);
  EXPECT_TRUE(m.command(cmd(CommandKind::kSetpoint, 10), allGood(), 0.0).applied);
  const CommandResult same = m.command(cmd(CommandKind::kSetpoint, 10), allGood(), 0.1);
  EXPECT_FALSE(same.applied);
  EXPECT_EQ(same.refusal, Refusal::kStaleSequence);
  EXPECT_EQ(same.field, "sequence");
  EXPECT_NE(same.reason.find("not newer than 10"), std::string::npos) << same.reason;
  EXPECT_EQ(m.command(cmd(CommandKind::kArm, 9), allGood(), 0.2).refusal, Refusal::kStaleSequence);
  EXPECT_EQ(m.mode(), VehicleMode::kDisarmed);
  // Another source, or the same tool restarted (a new epoch), counts afresh.
  EXPECT_TRUE(m.command(cmd(CommandKind::kSetpoint, 1, "holdfast-sil"), allGood(), 0.3).applied);
  EXPECT_TRUE(m.command(cmd(CommandKind::kArm, 1, "holdfast-operator", 2), allGood(), 0.4).applied);
  EXPECT_EQ(m.mode(), VehicleMode::kArmed);
}

TEST(VehicleMode, LinkLossTripsOnlyAfterAHeartbeatWhileArmedAndRecoversToHoldHere) {
  FailsafeSpec spec;
  spec.rules[static_cast<size_t>(Trigger::kLink)].action = FailsafeAction::kSurface;
  ModeMachine m(spec, false);
  ASSERT_TRUE(m.command(cmd(CommandKind::kArm, 1), allGood(), 0.0).applied);
  // No heartbeat ever: nothing to lose.
  for (double t = 0; t < 20; t += 0.02) m.update(none(), t);
  EXPECT_EQ(m.mode(), VehicleMode::kArmed);
  uint64_t seq = 2;
  for (double t = 20; t < 25; t += 0.5) {
    m.command(cmd(CommandKind::kHeartbeat, seq++), allGood(), t);
    m.update(none(), t);
  }
  EXPECT_TRUE(m.heartbeatSeenWhileArmed());
  m.takeEvents();
  // Last heartbeat at 24.5 s: the failsafe fires at 29.5 s, not before.
  double fired = -1;
  for (double t = 24.52; t < 35; t += 0.02) {
    m.update(none(), t);
    if (fired < 0 && m.mode() == VehicleMode::kFailsafe) fired = t;
  }
  EXPECT_NEAR(fired, 29.5, 0.021);
  EXPECT_EQ(m.label(), "FAILSAFE(surface)");
  EXPECT_TRUE(m.thrustAllowed());
  // The link comes back: hold where it is, not the mission.
  m.command(cmd(CommandKind::kHeartbeat, seq++), allGood(), 35.0);
  m.update(none(), 35.0);
  EXPECT_EQ(m.mode(), VehicleMode::kArmed);
  EXPECT_TRUE(m.takeHoldHere());
  const auto ev = m.takeEvents();
  ASSERT_EQ(ev.size(), 4u);
  EXPECT_EQ(ev[0].kind, "failsafe");
  EXPECT_EQ(ev[0].detail, "link: surface");
  EXPECT_EQ(ev[1].detail, "FAILSAFE(surface)");
  EXPECT_EQ(ev[2].detail, "link: cleared");
  EXPECT_EQ(ev[3].detail, "ARMED (every failsafe cleared: holding)");
}

TEST(VehicleMode, ATriggerMustHoldForItsTimeout) {
  ModeMachine m(FailsafeSpec{}, true);  // nav: 2 s, surface
  m.update(bad(Trigger::kNav), 1.0);
  m.update(bad(Trigger::kNav), 2.9);
  m.update(none(), 3.0);  // a blip clears the count
  m.update(bad(Trigger::kNav), 3.1);
  m.update(bad(Trigger::kNav), 5.0);
  EXPECT_EQ(m.mode(), VehicleMode::kArmed);
  m.update(bad(Trigger::kNav), 5.1);
  EXPECT_EQ(m.label(), "FAILSAFE(surface)");
}

TEST(VehicleMode, StackedFailsafesTakeTheMostSevereAndLatchedOnesStay) {
  FailsafeSpec spec;
  spec.rules[static_cast<size_t>(Trigger::kGeofence)].action = FailsafeAction::kHold;
  spec.rules[static_cast<size_t>(Trigger::kLeak)].action = FailsafeAction::kSurface;
  ModeMachine m(spec, true);
  m.update(bad(Trigger::kGeofence), 1.0);
  EXPECT_EQ(m.label(), "FAILSAFE(hold)");
  Conditions both = bad(Trigger::kGeofence);
  both.bad[static_cast<size_t>(Trigger::kLeak)] = true;
  m.update(both, 2.0);
  EXPECT_EQ(m.label(), "FAILSAFE(surface)");
  // The geofence clears, the leak is latched even when its sensor dries.
  m.update(none(), 3.0);
  EXPECT_EQ(m.label(), "FAILSAFE(surface)");
  EXPECT_TRUE(m.triggerActive(Trigger::kLeak));
  EXPECT_FALSE(m.triggerActive(Trigger::kGeofence));
  // Disarm, then arming is refused while the latch stands.
  EXPECT_TRUE(m.command(cmd(CommandKind::kDisarm, 1), allGood(), 4.0).applied);
  const CommandResult r = m.command(cmd(CommandKind::kArm, 2), allGood(), 4.1);
  EXPECT_EQ(r.refusal, Refusal::kFailsafeActive);
  EXPECT_NE(r.reason.find("leak"), std::string::npos);
}

TEST(VehicleMode, TheDisarmActionEndsDisarmedAndNeverReArms) {
  FailsafeSpec spec;
  spec.rules[static_cast<size_t>(Trigger::kDepth)].action = FailsafeAction::kDisarm;
  ModeMachine m(spec, true);
  m.update(bad(Trigger::kDepth), 1.0);
  EXPECT_EQ(m.mode(), VehicleMode::kDisarmed);
  EXPECT_FALSE(m.thrustAllowed());
  m.update(none(), 2.0);
  EXPECT_EQ(m.mode(), VehicleMode::kDisarmed);
}

TEST(VehicleMode, ADisabledRuleNeverFires) {
  FailsafeSpec spec;
  spec.rules[static_cast<size_t>(Trigger::kBattery)].enabled = false;
  ModeMachine m(spec, true);
  for (double t = 0; t < 60; t += 1) m.update(bad(Trigger::kBattery), t);
  EXPECT_EQ(m.mode(), VehicleMode::kArmed);
}

TEST(VehicleMode, FailsafesDoNotFireWhileDisarmed) {
  ModeMachine m(FailsafeSpec{}, false);
  for (double t = 0; t < 10; t += 0.5) m.update(bad(Trigger::kNav), t);
  EXPECT_EQ(m.mode(), VehicleMode::kDisarmed);
  EXPECT_TRUE(m.takeEvents().empty());
}

TEST(VehicleMode, NamesAndActionsRoundTrip) {
  FailsafeAction a;
  for (const char* n : {"hold", "goto", "surface", "disarm"}) {
    ASSERT_TRUE(parseAction(n, &a)) << n;
    EXPECT_STREQ(actionName(a), n);
  }
  EXPECT_FALSE(parseAction("Surface", &a));
  EXPECT_FALSE(parseAction("none", &a));
  EXPECT_EQ(modeLabel(VehicleMode::kFailsafe, FailsafeAction::kGoto), "FAILSAFE(goto)");
  EXPECT_EQ(modeLabel(VehicleMode::kEstop, FailsafeAction::kNone), "ESTOP");
}

}  // namespace
}  // namespace holdfast::ops
