// The vehicle's supervisor (common/ops/vehicle_ops.h, issue #12): auto-arm,
// arming checks, the reference at arming, the surface, hold and nav
// failsafes, and the sequence and box checks on commands and setpoints.
// Pure: a spec built here, times are arguments, one call of step() per period.
#include "common/ops/vehicle_ops.h"

#include <gtest/gtest.h>

#include "tests/support/ops_command.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace holdfast::ops {
namespace {

using model::Vec6;

constexpr double kDt = 0.02;

double timeOf(long long k) { return static_cast<double>(k) * kDt; }

Vec6 vec(double x, double y, double z, double phi = 0.0, double theta = 0.0, double psi = 0.0) {
  Vec6 v;
  v << x, y, z, phi, theta, psi;
  return v;
}

// Everything healthy: a fresh OK estimate, dry, full battery.
OpsInput good(double t, const Vec6& eta) {
  OpsInput in;
  in.t_s = t;
  in.eta = eta;
  in.nav_valid = in.nav_healthy = true;
  in.nav_lost = false;
  in.nav_age_s = 0.0;
  in.allocation_ok = in.config_ok = true;
  in.have_health = true;
  in.leak = false;
  in.battery_v = 16.0;
  return in;
}

bool startsWith(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

int countEvents(const std::vector<Event>& ev, const std::string& kind, const std::string& prefix) {
  return static_cast<int>(std::count_if(ev.begin(), ev.end(), [&](const Event& e) {
    return e.kind == kind && startsWith(e.detail, prefix);
  }));
}

std::string dump(const std::vector<Event>& ev) {
  std::string s;
  for (const Event& e : ev) s += "  " + std::to_string(e.t_s) + " " + e.kind + ": " + e.detail + "\n";
  return s;
}

VehicleOpsSpec spec() {
  VehicleOpsSpec s;  // the defaults: link 5 s hold, nav 2 s surface, leak surface (latched), ...
  s.auto_arm = true;
  s.surface_rate_m_s = 0.25;
  s.surfaced_depth_m = 0.15;
  return s;
}

TEST(VehicleOps, AutoArmWaitsForTheChecksArmsOnceAndNeverAfterAnEstop) {
  const Vec6 sp = vec(1, 2, 3);
  VehicleOps ops(spec(), sp, kDt);
  std::vector<Event> ev;
  long long k = 0;
  for (; k < 5; ++k) {
    OpsInput in = good(timeOf(k), sp);
    in.nav_healthy = false;  // the filter is still initialising
    const OpsOutput o = ops.step(in);
    EXPECT_EQ(o.mode, VehicleMode::kDisarmed) << "step " << k;
    EXPECT_FALSE(o.thrust_allowed) << "step " << k;
    for (auto& e : ops.takeEvents()) ev.push_back(e);
  }
  EXPECT_EQ(countEvents(ev, "mode", "ARMED"), 0) << dump(ev);
  {
    const OpsOutput o = ops.step(good(timeOf(k), sp));
    EXPECT_EQ(o.mode, VehicleMode::kArmed);
    EXPECT_EQ(o.label, "ARMED");
    EXPECT_TRUE(o.thrust_allowed);
    ++k;
  }
  for (; k < 50; ++k) ops.step(good(timeOf(k), sp));
  for (auto& e : ops.takeEvents()) ev.push_back(e);
  ASSERT_EQ(countEvents(ev, "mode", "ARMED (arm from auto-arm"), 1) << dump(ev);
  EXPECT_EQ(countEvents(ev, "mode", "ARMED"), 1) << dump(ev);
  const auto armed = std::find_if(ev.begin(), ev.end(), [](const Event& e) { return e.kind == "mode"; });
  EXPECT_NEAR(armed->t_s, timeOf(5), 1e-9);

  // E-stop, then reset: DISARMED for good, though every check passes.
  ev.clear();
  EXPECT_TRUE(ops.command(cmd(CommandKind::kEstop, 1), good(timeOf(k), sp)).applied);
  EXPECT_EQ(ops.step(good(timeOf(k), sp)).mode, VehicleMode::kEstop);
  ++k;
  EXPECT_TRUE(ops.command(cmd(CommandKind::kReset, 2), good(timeOf(k), sp)).applied);
  for (const long long end = k + 500; k < end; ++k) {
    const OpsOutput o = ops.step(good(timeOf(k), sp));
    ASSERT_EQ(o.mode, VehicleMode::kDisarmed) << "re-armed itself at step " << k;
    ASSERT_FALSE(o.thrust_allowed);
  }
  for (auto& e : ops.takeEvents()) ev.push_back(e);
  EXPECT_EQ(countEvents(ev, "mode", "ARMED"), 0) << dump(ev);
}

TEST(VehicleOps, AutoArmDoesNotArmAfterADisarmEither) {
  const Vec6 sp = vec(0, 0, 2);
  VehicleOps ops(spec(), sp, kDt);
  ASSERT_EQ(ops.step(good(0.0, sp)).mode, VehicleMode::kArmed);
  EXPECT_TRUE(ops.command(cmd(CommandKind::kDisarm, 1), good(kDt, sp)).applied);
  for (long long k = 1; k < 200; ++k) ASSERT_EQ(ops.step(good(timeOf(k), sp)).mode, VehicleMode::kDisarmed) << k;
}

// A restarted controller that heard no allocator status in its start-up
// wait runs in its configured mode (here: auto-armed). The allocator's first
// status, late, still carries its own E-stop latch: taken up, with its
// event, and the vehicle then behaves as after any E-stop (an arm refused,
// a reset to DISARMED). A late status of any other mode changes nothing.
TEST(VehicleOps, ALateAllocatorStatusWithItsEstopLatchedEstopsAndNothingElseDoes) {
  const Vec6 sp = vec(1, 0, 2);
  VehicleOps ops(spec(), sp, kDt);
  long long k = 0;
  ASSERT_EQ(ops.step(good(timeOf(k++), sp)).mode, VehicleMode::kArmed);
  for (VehicleMode m : {VehicleMode::kArmed, VehicleMode::kDisarmed, VehicleMode::kFailsafe}) {
    EXPECT_FALSE(ops.lateAllocatorStatus(m, good(timeOf(k), sp))) << modeName(m);
    EXPECT_EQ(ops.step(good(timeOf(k++), sp)).mode, VehicleMode::kArmed) << modeName(m);
  }
  ops.takeEvents();
  EXPECT_TRUE(ops.lateAllocatorStatus(VehicleMode::kEstop, good(timeOf(k), sp)));
  const OpsOutput o = ops.step(good(timeOf(k++), sp));
  EXPECT_EQ(o.mode, VehicleMode::kEstop);
  EXPECT_FALSE(o.thrust_allowed);
  const std::vector<Event> ev = ops.takeEvents();
  EXPECT_EQ(countEvents(ev, "failsafe", "estop: neutral output, latched until reset (from the allocator's latch)"), 1)
      << dump(ev);
  // Already in ESTOP: a second late status is no new E-stop.
  EXPECT_FALSE(ops.lateAllocatorStatus(VehicleMode::kEstop, good(timeOf(k), sp)));
  const CommandResult arm = ops.command(cmd(CommandKind::kArm, 1), good(timeOf(k), sp));
  EXPECT_FALSE(arm.applied);
  EXPECT_EQ(arm.refusal, Refusal::kEstopLatched);
  EXPECT_TRUE(ops.command(cmd(CommandKind::kReset, 2), good(timeOf(k), sp)).applied);
  for (const long long end = k + 100; k < end; ++k) ASSERT_EQ(ops.step(good(timeOf(k), sp)).mode, VehicleMode::kDisarmed) << k;
}

TEST(VehicleOps, AnArmCommandIsRefusedWhileNavigationIsUnhealthy) {
  VehicleOpsSpec s = spec();
  s.auto_arm = false;
  const Vec6 sp = vec(0, 0, 2);
  VehicleOps ops(s, sp, kDt);
  ops.step(good(0.0, sp));
  OpsInput in = good(kDt, sp);
  in.nav_healthy = false;
  const CommandResult r = ops.command(cmd(CommandKind::kArm, 1), in);
  EXPECT_FALSE(r.applied);
  EXPECT_EQ(r.refusal, Refusal::kArmingCheck);
  EXPECT_EQ(r.field, "navigation");
  EXPECT_EQ(ops.lastRefusal().refusal, Refusal::kArmingCheck);
  const OpsOutput o = ops.step(in);
  EXPECT_EQ(o.mode, VehicleMode::kDisarmed);
  EXPECT_FALSE(o.thrust_allowed);
  const auto ev = ops.takeEvents();
  EXPECT_EQ(countEvents(ev, "refusal", "arm #1 from holdfast-operator: arming_check (navigation)"), 1) << dump(ev);
  // Without auto-arm nothing arms it later either.
  for (long long k = 2; k < 100; ++k) ASSERT_EQ(ops.step(good(timeOf(k), sp)).mode, VehicleMode::kDisarmed);
}

VehicleOpsSpec guided() {
  VehicleOpsSpec s = spec();
  s.auto_arm = false;
  s.reference.enabled = true;
  s.reference.natural_frequency = Vec6::Constant(0.6);
  s.reference.max_speed << 0.4, 0.4, 0.25, 0.2, 0.2, 0.3;
  s.reference.max_accel << 0.05, 0.05, 0.05, 0.1, 0.1, 0.1;
  return s;
}

TEST(VehicleOps, ArmingStartsTheReferenceAtTheEstimateNotTheSetpoint) {
  const Vec6 sp = vec(10, -5, 4, 0, 0, 1.0);
  VehicleOps ops(guided(), sp, kDt);
  // The estimate wanders while disarmed.
  long long k = 0;
  for (; k < 50; ++k) ops.step(good(timeOf(k), vec(0.01 * k, 0, 1)));
  const Vec6 here = vec(2, 1, 3, 0, 0, -0.5);
  ASSERT_TRUE(ops.command(cmd(CommandKind::kArm, 1), good(timeOf(k), here)).applied);
  const OpsOutput o = ops.step(good(timeOf(k), here));
  ++k;
  ASSERT_EQ(o.mode, VehicleMode::kArmed);
  ASSERT_TRUE(o.thrust_allowed);
  EXPECT_LT((o.eta_ref - here).cwiseAbs().maxCoeff(), 1e-3) << "eta_ref " << o.eta_ref.transpose();
  EXPECT_EQ(o.target, sp);
  // From there it goes to the setpoint within its limits, not in a step.
  Vec6 prev = o.eta_ref;
  for (const long long end = k + 500; k < end; ++k) {
    const OpsOutput s = ops.step(good(timeOf(k), here));
    for (int i = 0; i < 3; ++i) {
      ASSERT_LE(std::abs(s.eta_ref(i) - prev(i)), 0.4 * kDt + 1e-9) << "axis " << i << " step " << k;
    }
    prev = s.eta_ref;
  }
  EXPECT_GT(prev(0), here(0) + 1.0) << "the reference does not move towards the setpoint";
  EXPECT_LT(prev(0), sp(0));
}

TEST(VehicleOps, ArmingAfterNoEstimateYetStillStartsAtTheEstimate) {
  // Before the filter has an estimate the reference has nothing to wait at;
  // the first estimate arrives with the arm command.
  const Vec6 sp = vec(10, -5, 4);
  VehicleOps ops(guided(), sp, kDt);
  long long k = 0;
  for (; k < 20; ++k) {
    OpsInput in = good(timeOf(k), Vec6::Zero());
    in.nav_valid = in.nav_healthy = false;
    ops.step(in);
  }
  const Vec6 here = vec(-3, 2, 6);
  ASSERT_TRUE(ops.command(cmd(CommandKind::kArm, 1), good(timeOf(k), here)).applied);
  const OpsOutput o = ops.step(good(timeOf(k), here));
  ASSERT_EQ(o.mode, VehicleMode::kArmed);
  EXPECT_LT((o.eta_ref - here).cwiseAbs().maxCoeff(), 1e-3) << "eta_ref " << o.eta_ref.transpose();
}

TEST(VehicleOps, ALeakSurfacesAtTheRateThenGoesNeutralAtTheTop) {
  const VehicleOpsSpec s = spec();
  const Vec6 sp = vec(1, 2, 3);
  VehicleOps ops(s, sp, kDt);
  long long k = 0;
  for (; k < 100; ++k) ASSERT_EQ(ops.step(good(timeOf(k), sp)).mode, VehicleMode::kArmed);
  ops.takeEvents();
  const double t_leak = timeOf(k);
  // The vehicle follows the ramp 0.3 m behind it; the leak is reported from t_leak on.
  Vec6 eta = sp;
  bool neutral = false;
  double t_neutral = -1.0;
  std::vector<Event> ev;
  for (; k < 100 + static_cast<long long>(40.0 / kDt); ++k) {
    const double t = timeOf(k);
    OpsInput in = good(t, eta);
    in.leak = t < t_leak + 1.0;  // a latched failsafe: the leak reading may come and go
    const OpsOutput o = ops.step(in);
    for (auto& e : ops.takeEvents()) ev.push_back(e);
    ASSERT_EQ(o.label, "FAILSAFE(surface)") << "t " << t;
    ASSERT_EQ(o.action, FailsafeAction::kSurface);
    const double want_z = std::max(0.0, sp(2) - s.surface_rate_m_s * (t - t_leak));
    ASSERT_NEAR(o.target(2), want_z, 1e-9) << "t " << t;
    EXPECT_EQ(o.target(0), sp(0));
    EXPECT_EQ(o.target(1), sp(1));
    if (!neutral && !o.thrust_allowed) {
      neutral = true;
      t_neutral = t;
      EXPECT_EQ(o.target(2), 0.0);
      EXPECT_LE(eta(2), s.surfaced_depth_m);
    }
    if (neutral) {
      ASSERT_FALSE(o.thrust_allowed) << "thrust again at the surface, t " << t;
    } else {
      ASSERT_TRUE(o.thrust_allowed) << "t " << t << " eta z " << eta(2) << " target z " << o.target(2);
      ASSERT_NEAR(o.eta_ref(2), o.target(2), 1e-9) << "the climb is the ramp";
    }
    eta(2) = std::max(-0.05, o.target(2) + 0.3 - (t - t_leak > 12.0 ? 0.1 * (t - t_leak - 12.0) : 0.0));
  }
  ASSERT_TRUE(neutral) << dump(ev);
  // The ramp reaches 0 at 12 s; the vehicle, 0.3 m behind, reaches 0.15 m 1.5 s later.
  EXPECT_NEAR(t_neutral - t_leak, 13.5, 2 * kDt + 1e-9);
  EXPECT_EQ(countEvents(ev, "failsafe", "surface: at the surface: neutral thrust"), 1) << dump(ev);
  EXPECT_EQ(countEvents(ev, "failsafe", "leak: surface"), 1) << dump(ev);
  EXPECT_EQ(ops.machine().mode(), VehicleMode::kFailsafe);
}

// Armed from step 0 with a heartbeat every period until `last_hb`, none
// until `resume`, then again; the estimate is `eta` throughout.
struct LinkRun {
  std::vector<OpsOutput> out;
  std::vector<Event> events;
};
LinkRun linkRun(VehicleOps* ops, const Vec6& eta, long long last_hb, long long resume, long long steps) {
  LinkRun r;
  uint64_t seq = 0;
  for (long long k = 0; k < steps; ++k) {
    const OpsInput in = good(timeOf(k), eta);
    if (k <= last_hb || k >= resume) ops->command(cmd(CommandKind::kHeartbeat, ++seq, "holdfast-sil"), in);
    r.out.push_back(ops->step(in));
    for (auto& e : ops->takeEvents()) r.events.push_back(e);
  }
  return r;
}

TEST(VehicleOps, LinkLossHoldsAfterTheTimeoutAndRecoveryKeepsTheSetpoint) {
  const VehicleOpsSpec s = spec();
  ASSERT_EQ(s.failsafe.rules[static_cast<size_t>(Trigger::kLink)].action, FailsafeAction::kHold);
  const double timeout = s.failsafe.rules[static_cast<size_t>(Trigger::kLink)].timeout_s;
  const Vec6 sp = vec(1, 2, 3, 0, 0, 0.5), eta = vec(1.3, 2.1, 3.2, 0.02, -0.01, 0.45);
  VehicleOps ops(s, sp, kDt);
  const long long last_hb = 499, resume = 1000;  // 9.98 s, 20 s
  const LinkRun r = linkRun(&ops, eta, last_hb, resume, 1200);
  long long first_fs = -1, back = -1;
  for (long long k = 0; k < 1200; ++k) {
    const OpsOutput& o = r.out[static_cast<size_t>(k)];
    if (first_fs < 0 && o.mode == VehicleMode::kFailsafe) first_fs = k;
    if (first_fs >= 0 && back < 0 && o.mode == VehicleMode::kArmed) back = k;
  }
  ASSERT_GE(first_fs, 0) << dump(r.events);
  EXPECT_NEAR(timeOf(first_fs), timeOf(last_hb) + timeout, 1e-9) << dump(r.events);
  EXPECT_EQ(r.out[static_cast<size_t>(first_fs)].label, "FAILSAFE(hold)");
  EXPECT_TRUE(r.out[static_cast<size_t>(first_fs)].thrust_allowed);
  EXPECT_EQ(r.out[static_cast<size_t>(first_fs)].target, sp) << "hold keeps station on the setpoint";
  EXPECT_EQ(countEvents(r.events, "failsafe", "link: hold"), 1) << dump(r.events);
  ASSERT_EQ(back, resume) << dump(r.events);
  EXPECT_EQ(countEvents(r.events, "failsafe", "link: cleared"), 1) << dump(r.events);
  EXPECT_EQ(ops.activeSetpoint(), sp) << "after hold the setpoint is unchanged";
  EXPECT_EQ(r.out.back().target, sp);
  EXPECT_EQ(r.out.back().mode, VehicleMode::kArmed);
}

TEST(VehicleOps, AfterALinkSurfaceRecoveryHoldsWhereTheVehicleIs) {
  VehicleOpsSpec s = spec();
  s.failsafe.rules[static_cast<size_t>(Trigger::kLink)].action = FailsafeAction::kSurface;
  const Vec6 sp = vec(1, 2, 3, 0, 0, 0.5), eta = vec(1.3, 2.1, 3.2, 0.02, -0.01, 0.45);
  VehicleOps ops(s, sp, kDt);
  const LinkRun r = linkRun(&ops, eta, 499, 1000, 1200);
  EXPECT_EQ(countEvents(r.events, "failsafe", "link: surface"), 1) << dump(r.events);
  EXPECT_EQ(r.out[800].label, "FAILSAFE(surface)");
  EXPECT_LT(r.out[999].target(2), sp(2) - 0.5) << "the surface action climbs";
  ASSERT_EQ(r.out[1000].mode, VehicleMode::kArmed) << dump(r.events);
  const Vec6 here = vec(eta(0), eta(1), eta(2), 0, 0, eta(5));
  EXPECT_EQ(ops.activeSetpoint(), here) << "recovery from surface holds here (level), not the old setpoint";
  EXPECT_EQ(r.out.back().target, here);
}

TEST(VehicleOps, ALinkReplayingOldHeartbeatsStillTimesOut) {
  const VehicleOpsSpec s = spec();
  const Vec6 sp = vec(0, 0, 2);
  VehicleOps ops(s, sp, kDt);
  std::vector<Event> ev;
  long long fs = -1;
  for (long long k = 0; k < 800; ++k) {
    const OpsInput in = good(timeOf(k), sp);
    // Fresh heartbeats for 2 s, then only duplicates of the last one.
    ops.command(cmd(CommandKind::kHeartbeat, static_cast<uint64_t>(std::min<long long>(k, 99) + 1)), in);
    const OpsOutput o = ops.step(in);
    for (auto& e : ops.takeEvents()) ev.push_back(e);
    if (fs < 0 && o.mode == VehicleMode::kFailsafe) fs = k;
  }
  ASSERT_GE(fs, 0) << "duplicate heartbeats kept the link alive\n" << dump(ev);
  EXPECT_NEAR(timeOf(fs), timeOf(99) + 5.0, 1e-9);
  EXPECT_EQ(countEvents(ev, "refusal", ""), 0) << "a stale heartbeat is dropped silently\n" << dump(ev);
}

TEST(VehicleOps, LostNavigationGoesNeutralAfterItsTimeoutWhateverTheAction) {
  for (const FailsafeAction action : {FailsafeAction::kHold, FailsafeAction::kGoto, FailsafeAction::kSurface}) {
    SCOPED_TRACE(actionName(action));
    VehicleOpsSpec s = spec();
    auto& rule = s.failsafe.rules[static_cast<size_t>(Trigger::kNav)];
    rule.action = action;
    const double timeout = rule.timeout_s;
    ASSERT_GT(timeout, 0.0);
    const Vec6 sp = vec(1, 2, 3);
    VehicleOps ops(s, sp, kDt);
    std::vector<Event> ev;
    const long long lost_at = 200;
    long long fired = -1;
    for (long long k = 0; k < 600; ++k) {
      OpsInput in = good(timeOf(k), sp);
      if (k >= lost_at) {
        in.nav_lost = true;     // no DVL and no fix: the estimate dead-reckons
        in.nav_healthy = false;
      }
      const OpsOutput o = ops.step(in);
      for (auto& e : ops.takeEvents()) ev.push_back(e);
      if (fired < 0 && o.mode == VehicleMode::kFailsafe) fired = k;
      if (fired >= 0) {
        ASSERT_FALSE(o.thrust_allowed) << "driving on a lost estimate at step " << k;
        ASSERT_EQ(o.label, std::string("FAILSAFE(") + actionName(action) + ")");
      } else {
        ASSERT_TRUE(o.thrust_allowed) << "step " << k;
      }
    }
    ASSERT_GE(fired, 0) << dump(ev);
    EXPECT_NEAR(timeOf(fired) - timeOf(lost_at), timeout, 1e-9);
    EXPECT_EQ(countEvents(ev, "failsafe", std::string("nav: ") + actionName(action)), 1) << dump(ev);
  }
}

TEST(VehicleOps, AStaleEstimateIsLostNavigationToo) {
  const VehicleOpsSpec s = spec();
  const Vec6 sp = vec(1, 2, 3);
  VehicleOps ops(s, sp, kDt);
  long long fired = -1;
  for (long long k = 0; k < 600 && fired < 0; ++k) {
    OpsInput in = good(timeOf(k), sp);
    if (k >= 100) in.nav_age_s = timeOf(k - 100);  // the estimate stopped updating at 2 s
    const OpsOutput o = ops.step(in);
    if (o.mode == VehicleMode::kFailsafe) {
      fired = k;
      EXPECT_FALSE(o.thrust_allowed);
    }
  }
  ASSERT_GE(fired, 0);
  // Stale after nav_stale_s, then the rule's timeout.
  EXPECT_NEAR(timeOf(fired), 2.0 + s.nav_stale_s + s.failsafe.rules[static_cast<size_t>(Trigger::kNav)].timeout_s,
              2 * kDt);
}

TEST(VehicleOps, SetpointSequenceAndBoxChecksAndTheEstopIsNeverRefused) {
  VehicleOpsSpec s = spec();
  s.auto_arm = false;
  const Vec6 sp = vec(0, 0, 2);
  VehicleOps ops(s, sp, kDt);
  ops.step(good(0.0, sp));
  const Vec6 a = vec(5, 5, 5), b = vec(6, 6, 6);
  EXPECT_TRUE(ops.setpoint(a, cmd(CommandKind::kSetpoint, 5), 0.1).applied);
  EXPECT_EQ(ops.activeSetpoint(), a);
  for (const uint64_t seq : {5u, 4u}) {
    const CommandResult r = ops.setpoint(b, cmd(CommandKind::kSetpoint, seq), 0.2);
    EXPECT_FALSE(r.applied) << seq;
    EXPECT_EQ(r.refusal, Refusal::kStaleSequence) << seq;
    EXPECT_EQ(r.field, "sequence") << seq;
    EXPECT_EQ(ops.activeSetpoint(), a) << seq;
  }
  // Another source counts on its own; a restarted tool (new epoch) too.
  EXPECT_TRUE(ops.setpoint(b, cmd(CommandKind::kSetpoint, 1, "holdfast-mission"), 0.3).applied);
  EXPECT_TRUE(ops.setpoint(a, cmd(CommandKind::kSetpoint, 1, "holdfast-operator", 2), 0.35).applied);
  EXPECT_EQ(ops.activeSetpoint(), a);
  // Outside the box (z 200 m below the 50 m limit), and beyond the tilt limit.
  const CommandResult deep = ops.setpoint(vec(0, 0, 200), cmd(CommandKind::kSetpoint, 6), 0.4);
  EXPECT_FALSE(deep.applied);
  EXPECT_EQ(deep.refusal, Refusal::kOutOfBox);
  EXPECT_EQ(deep.field, "setpoint");
  const CommandResult tilted = ops.setpoint(vec(0, 0, 2, 1.0, 0, 0), cmd(CommandKind::kSetpoint, 7), 0.45);
  EXPECT_EQ(tilted.refusal, Refusal::kOutOfBox);
  EXPECT_EQ(ops.activeSetpoint(), a);
  EXPECT_EQ(ops.lastRefusal().refusal, Refusal::kOutOfBox);
  auto ev = ops.takeEvents();
  EXPECT_EQ(countEvents(ev, "refusal", "setpoint #5 from holdfast-operator: stale_sequence (sequence)"), 1) << dump(ev);
  EXPECT_EQ(countEvents(ev, "refusal", "setpoint #6 from holdfast-operator: out_of_box (setpoint)"), 1) << dump(ev);
  // A newer, good one after the refusals goes through.
  EXPECT_TRUE(ops.setpoint(b, cmd(CommandKind::kSetpoint, 8), 0.5).applied);

  // E-stop, reset, and the same E-stop again (an old sequence): still applied.
  EXPECT_TRUE(ops.command(cmd(CommandKind::kArm, 9), good(0.5, sp)).applied);
  EXPECT_EQ(ops.step(good(0.52, sp)).mode, VehicleMode::kArmed);
  EXPECT_TRUE(ops.command(cmd(CommandKind::kEstop, 10), good(0.54, sp)).applied);
  EXPECT_EQ(ops.step(good(0.54, sp)).mode, VehicleMode::kEstop);
  EXPECT_TRUE(ops.command(cmd(CommandKind::kReset, 11), good(0.56, sp)).applied);
  EXPECT_EQ(ops.step(good(0.56, sp)).mode, VehicleMode::kDisarmed);
  EXPECT_TRUE(ops.command(cmd(CommandKind::kEstop, 10), good(0.58, sp)).applied);
  const OpsOutput o = ops.step(good(0.58, sp));
  EXPECT_EQ(o.mode, VehicleMode::kEstop);
  EXPECT_FALSE(o.thrust_allowed);
  EXPECT_TRUE(ops.command(cmd(CommandKind::kEstop, 3), good(0.6, sp)).applied);
  EXPECT_EQ(ops.step(good(0.6, sp)).mode, VehicleMode::kEstop);
}

TEST(VehicleOps, ARepeatedHeartbeatIsDroppedWithoutARefusal) {
  VehicleOps ops(spec(), vec(0, 0, 2), kDt);
  ops.step(good(0.0, vec(0, 0, 2)));
  ops.takeEvents();
  EXPECT_TRUE(ops.command(cmd(CommandKind::kHeartbeat, 10), good(0.02, vec(0, 0, 2))).applied);
  ops.command(cmd(CommandKind::kHeartbeat, 10), good(0.04, vec(0, 0, 2)));
  ops.command(cmd(CommandKind::kHeartbeat, 9), good(0.06, vec(0, 0, 2)));
  ops.step(good(0.06, vec(0, 0, 2)));
  const auto ev = ops.takeEvents();
  EXPECT_EQ(countEvents(ev, "refusal", ""), 0) << dump(ev);
  EXPECT_EQ(ops.lastRefusal().refusal, Refusal::kNone);
}

}  // namespace
}  // namespace holdfast::ops

namespace holdfast::ops {
namespace {

TEST(VehicleOps, TheGeofenceWithGotoSteersToTheSafePoseAndStacksUnderALeak) {
  VehicleOpsSpec s = spec();
  s.geofence_min_m = model::Vec3(-10, -10, -1);
  s.geofence_max_m = model::Vec3(10, 10, 50);
  s.failsafe.rules[static_cast<size_t>(Trigger::kGeofence)].action = FailsafeAction::kGoto;
  s.goto_pose = vec(1, 2, 3);
  VehicleOps ops(s, vec(0, 0, 2), kDt);
  long long k = 0;
  OpsOutput out = ops.step(good(timeOf(k++), vec(0, 0, 2)));
  ASSERT_EQ(out.mode, VehicleMode::kArmed);
  // Outside the fence (x = 12 m): goto, the reference steered to the safe pose.
  out = ops.step(good(timeOf(k++), vec(12, 0, 2)));
  EXPECT_EQ(out.label, "FAILSAFE(goto)");
  EXPECT_TRUE(out.thrust_allowed);
  EXPECT_EQ(out.target, s.goto_pose);
  // A leak on top: surface is more severe than goto, and wins.
  OpsInput wet = good(timeOf(k++), vec(12, 0, 2));
  wet.leak = true;
  out = ops.step(wet);
  EXPECT_EQ(out.label, "FAILSAFE(surface)");
  EXPECT_LT(out.target(2), 2.0 + 1e-12);
  EXPECT_EQ(out.target(0), out.eta_ref(0));
}

}  // namespace
}  // namespace holdfast::ops

namespace holdfast::ops {
namespace {

TEST(VehicleOps, ACommandOfUnknownKindIsRefusedNamingIt) {
  VehicleOps ops(spec(), vec(0, 0, 2), kDt);
  ops.step(good(0.0, vec(0, 0, 2)));
  ops.takeEvents();
  const CommandResult r = ops.command(cmd(static_cast<CommandKind>(200), 1), good(0.02, vec(0, 0, 2)));
  EXPECT_FALSE(r.applied);
  EXPECT_EQ(r.refusal, Refusal::kUnknownCommand);
  EXPECT_EQ(r.field, "kind");
  EXPECT_NE(r.reason.find("kind 200"), std::string::npos) << r.reason;
  const auto ev = ops.takeEvents();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].kind, "refusal");
  EXPECT_EQ(ops.machine().mode(), VehicleMode::kArmed);
}

}  // namespace
}  // namespace holdfast::ops

namespace holdfast::ops {
namespace {

TEST(VehicleOps, ARestartDuringAHoldFailsafeKeepsTheRestoredSetpoint) {
  VehicleOps ops(spec(), vec(0, 0, 2), kDt);
  ops.restore(VehicleMode::kFailsafe, FailsafeAction::kHold, vec(0.3, 0, 2));
  ops.restoreSetpoint(vec(4, 5, 6));
  // Its trigger is not active in the new process: back to ARMED, on the setpoint that was in use.
  const OpsOutput out = ops.step(good(0.0, vec(0.3, 0, 2)));
  EXPECT_EQ(out.mode, VehicleMode::kArmed);
  EXPECT_EQ(ops.activeSetpoint(), vec(4, 5, 6));
}

}  // namespace
}  // namespace holdfast::ops
