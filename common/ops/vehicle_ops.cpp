#include "common/ops/vehicle_ops.h"

#include <algorithm>
#include <cmath>

namespace holdfast::ops {

bool parseCommandKind(const std::string& text, CommandKind* out) {
  for (CommandKind k : {CommandKind::kArm, CommandKind::kDisarm, CommandKind::kEstop, CommandKind::kReset,
                        CommandKind::kHeartbeat}) {
    if (text == commandName(k)) {
      *out = k;
      return true;
    }
  }
  return false;
}

VehicleOps::VehicleOps(const VehicleOpsSpec& spec, const model::Vec6& configured_setpoint, double dt)
    : spec_(spec),
      dt_(dt),
      machine_(spec.failsafe, false),
      reference_(spec.reference, dt),
      setpoint_(configured_setpoint),
      target_(configured_setpoint),
      auto_arm_pending_(spec.auto_arm) {
  reference_.reset(configured_setpoint);
}

ArmingInputs VehicleOps::armingInputs(const OpsInput& in) const {
  ArmingInputs a;
  a.config_ok = in.config_ok;
  a.nav_fresh = in.nav_valid && in.nav_age_s <= spec_.nav_stale_s;
  a.nav_healthy = in.nav_healthy;
  a.allocation_ok = in.allocation_ok;
  model::Vec6 sp = setpoint_;
  std::string why;
  a.setpoint_in_box = checkSetpoint(&sp, spec_.operations, &why);
  return a;
}

Conditions VehicleOps::conditions(const OpsInput& in) const {
  Conditions c;
  auto bad = [&](Trigger t) -> bool& { return c.bad[static_cast<size_t>(t)]; };
  bad(Trigger::kNav) = !in.nav_valid || in.nav_lost || in.nav_age_s > spec_.nav_stale_s;
  if (in.nav_valid) {
    bad(Trigger::kDepth) = in.eta(2) > spec_.depth_limit_m;
    for (int i = 0; i < 3; ++i) {
      if (in.eta(i) < spec_.geofence_min_m(i) || in.eta(i) > spec_.geofence_max_m(i)) bad(Trigger::kGeofence) = true;
    }
  }
  bad(Trigger::kLeak) = in.have_health && in.leak;
  bad(Trigger::kBattery) = in.have_health && in.battery_v < spec_.battery_min_v;
  return c;
}

CommandResult VehicleOps::command(const Command& c, const OpsInput& in) {
  // Over the wire the kind is a number: anything but the five commands is
  // refused, naming it (a setpoint has its own topic).
  const int kind = static_cast<int>(c.kind);
  if (kind < 0 || kind > static_cast<int>(CommandKind::kHeartbeat)) {
    CommandResult r;
    r.refusal = Refusal::kUnknownCommand;
    r.field = "kind";
    r.reason = "kind " + std::to_string(kind) + " is not one of 0 arm, 1 disarm, 2 estop, 3 reset, 4 heartbeat";
    events_.push_back({in.t_s, "refusal", "command #" + std::to_string(c.sequence) + " from " + c.source + ": " +
                                              refusalName(r.refusal) + " (kind): " + r.reason});
    last_refusal_ = r;
    return r;
  }
  if (c.kind == CommandKind::kDisarm || c.kind == CommandKind::kEstop) auto_arm_pending_ = false;
  const CommandResult r = machine_.command(c, armingInputs(in), in.t_s);
  if (!r.applied && c.kind != CommandKind::kHeartbeat) last_refusal_ = r;
  return r;
}

CommandResult VehicleOps::setpoint(const model::Vec6& eta_d, const Command& c, double t_s) {
  Command sc = c;
  sc.kind = CommandKind::kSetpoint;
  CommandResult r = machine_.command(sc, ArmingInputs{}, t_s);
  if (!r.applied) {
    last_refusal_ = r;
    return r;
  }
  model::Vec6 want = eta_d;
  std::string why;
  if (!checkSetpoint(&want, spec_.operations, &why)) {
    r.applied = false;
    r.refusal = Refusal::kOutOfBox;
    r.field = "setpoint";
    r.reason = why;
    events_.push_back({t_s, "refusal", "setpoint #" + std::to_string(c.sequence) + " from " + c.source + ": " +
                                           refusalName(r.refusal) + " (setpoint): " + why});
    last_refusal_ = r;
    return r;
  }
  setpoint_ = want;
  return r;
}

OpsOutput VehicleOps::step(const OpsInput& in) {
  if (first_step_) {
    first_step_ = false;
    if (in.nav_valid) reference_.reset(in.eta);
  }
  if (auto_arm_pending_ && machine_.mode() == VehicleMode::kDisarmed) {
    const ArmingInputs a = armingInputs(in);
    std::string field, reason;
    if (armingChecksPass(a, &field, &reason)) {
      Command c;
      c.kind = CommandKind::kArm;
      c.source = "auto-arm";
      c.sequence = ++auto_sequence_;
      if (machine_.command(c, a, in.t_s).applied) auto_arm_pending_ = false;
    }
  }
  machine_.update(conditions(in), in.t_s);
  if (machine_.takeArmed()) {
    // Arming never commands a step: the reference starts where the vehicle is.
    reference_.reset(in.eta);
  }
  if (machine_.takeHoldHere() && prev_action_ != FailsafeAction::kHold) {
    // Every failsafe cleared after one that moved the vehicle (surface,
    // goto): hold here, not resume a mission. After "hold" the vehicle is
    // still on its setpoint and keeps it.
    setpoint_ = in.eta;
    setpoint_(3) = setpoint_(4) = 0.0;
  }
  OpsOutput out;
  out.mode = machine_.mode();
  out.action = machine_.action();
  out.label = machine_.label();
  const bool failsafe = out.mode == VehicleMode::kFailsafe;
  if (failsafe && out.action == FailsafeAction::kSurface) {
    if (!surfacing_) {
      surfacing_ = true;
      surfaced_ = false;
      surface_t0_ = in.t_s;
      // From where the vehicle is (not where a goto's reference was going).
      surface_from_ = in.nav_valid ? in.eta : reference_.pose();
    }
    target_ = surface_from_;
    target_(2) = std::max(0.0, surface_from_(2) - spec_.surface_rate_m_s * (in.t_s - surface_t0_));
    target_(3) = target_(4) = 0.0;
    if (!surfaced_ && target_(2) <= 0.0 && in.nav_valid && in.eta(2) <= spec_.surfaced_depth_m) {
      surfaced_ = true;
      events_.push_back({in.t_s, "failsafe", "surface: at the surface: neutral thrust"});
    }
  } else {
    surfacing_ = surfaced_ = false;
    target_ = failsafe && out.action == FailsafeAction::kGoto ? spec_.goto_pose : setpoint_;
  }
  // The nav failsafe: no estimate to close the loop on, so whatever its
  // action, neutral thrust (a positively buoyant vehicle rises by itself).
  const bool nav_out = machine_.triggerActive(Trigger::kNav);
  out.thrust_allowed = machine_.thrustAllowed() && !surfaced_ && !nav_out && in.nav_valid;
  if (out.thrust_allowed) {
    if (failsafe && out.action == FailsafeAction::kSurface) {
      // The climb is the ramp itself (already rate-limited), not a second filter on it.
      reference_.reset(target_);
      out.eta_ref = target_;
    } else {
      out.eta_ref = reference_.step(target_);
    }
  } else {
    // Neutral: the reference waits where the vehicle is, so that going live
    // again never commands a step.
    if (in.nav_valid) reference_.reset(in.eta);
    out.eta_ref = reference_.pose();
  }
  out.target = target_;
  prev_action_ = out.action;
  return out;
}

void VehicleOps::preview(int stages, std::vector<model::Vec6>* out) const { reference_.preview(target_, stages, out); }

void VehicleOps::restore(VehicleMode mode, FailsafeAction action, const model::Vec6& eta_now) {
  machine_.restore(mode, action);
  // As if the restored action had been running: after "hold" the setpoint
  // is kept when the re-evaluated triggers clear, as without the restart.
  prev_action_ = mode == VehicleMode::kFailsafe ? action : FailsafeAction::kNone;
  auto_arm_pending_ = false;
  reference_.reset(eta_now);
}

bool VehicleOps::lateAllocatorStatus(VehicleMode heard, const OpsInput& in) {
  if (heard != VehicleMode::kEstop || machine_.mode() == VehicleMode::kEstop) return false;
  Command c;
  c.kind = CommandKind::kEstop;
  c.source = "the allocator's latch";
  return command(c, in).applied;
}

std::vector<Event> VehicleOps::takeEvents() {
  std::vector<Event> out = machine_.takeEvents();
  for (auto& e : events_) out.push_back(std::move(e));
  events_.clear();
  std::stable_sort(out.begin(), out.end(), [](const Event& a, const Event& b) { return a.t_s < b.t_s; });
  return out;
}

}  // namespace holdfast::ops
