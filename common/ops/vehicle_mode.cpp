#include "common/ops/vehicle_mode.h"

#include <algorithm>

namespace holdfast::ops {

const char* modeName(VehicleMode m) {
  switch (m) {
    case VehicleMode::kDisarmed: return "DISARMED";
    case VehicleMode::kArmed: return "ARMED";
    case VehicleMode::kEstop: return "ESTOP";
    case VehicleMode::kFailsafe: return "FAILSAFE";
  }
  return "?";
}

const char* actionName(FailsafeAction a) {
  switch (a) {
    case FailsafeAction::kNone: return "none";
    case FailsafeAction::kHold: return "hold";
    case FailsafeAction::kGoto: return "goto";
    case FailsafeAction::kSurface: return "surface";
    case FailsafeAction::kDisarm: return "disarm";
  }
  return "?";
}

std::string modeLabel(VehicleMode m, FailsafeAction a) {
  if (m == VehicleMode::kFailsafe) return std::string("FAILSAFE(") + actionName(a) + ")";
  return modeName(m);
}

const char* triggerName(Trigger t) {
  switch (t) {
    case Trigger::kLink: return "link";
    case Trigger::kNav: return "nav";
    case Trigger::kDepth: return "depth";
    case Trigger::kGeofence: return "geofence";
    case Trigger::kLeak: return "leak";
    case Trigger::kBattery: return "battery";
  }
  return "?";
}

const char* commandName(CommandKind k) {
  switch (k) {
    case CommandKind::kArm: return "arm";
    case CommandKind::kDisarm: return "disarm";
    case CommandKind::kEstop: return "estop";
    case CommandKind::kReset: return "reset";
    case CommandKind::kHeartbeat: return "heartbeat";
    case CommandKind::kSetpoint: return "setpoint";
  }
  return "?";
}

const char* refusalName(Refusal r) {
  switch (r) {
    case Refusal::kNone: return "none";
    case Refusal::kStaleSequence: return "stale_sequence";
    case Refusal::kArmingCheck: return "arming_check";
    case Refusal::kEstopLatched: return "estop_latched";
    case Refusal::kNotInEstop: return "not_in_estop";
    case Refusal::kFailsafeActive: return "failsafe_active";
    case Refusal::kOutOfBox: return "out_of_box";
    case Refusal::kUnknownCommand: return "unknown_command";
  }
  return "?";
}

bool parseAction(const std::string& text, FailsafeAction* out) {
  for (FailsafeAction a : {FailsafeAction::kHold, FailsafeAction::kGoto, FailsafeAction::kSurface, FailsafeAction::kDisarm}) {
    if (text == actionName(a)) {
      *out = a;
      return true;
    }
  }
  return false;
}

bool armingChecksPass(const ArmingInputs& in, std::string* field, std::string* reason) {
  const struct {
    bool ok;
    const char* field;
    const char* reason;
  } checks[] = {
      {in.config_ok, "config", "the configuration check failed"},
      {in.nav_fresh, "navigation", "no fresh navigation estimate"},
      {in.nav_healthy, "navigation", "the navigation filter is not healthy"},
      {in.allocation_ok, "thrusters", "the working thrusters no longer span every controlled axis"},
      {in.setpoint_in_box, "setpoint", "the setpoint is outside the operations box"},
  };
  for (const auto& c : checks) {
    if (!c.ok) {
      *field = c.field;
      *reason = c.reason;
      return false;
    }
  }
  return true;
}

ModeMachine::ModeMachine(const FailsafeSpec& spec, bool start_armed)
    : spec_(spec), mode_(start_armed ? VehicleMode::kArmed : VehicleMode::kDisarmed), armed_edge_(start_armed) {}

bool ModeMachine::thrustAllowed() const {
  if (mode_ == VehicleMode::kArmed) return true;
  return mode_ == VehicleMode::kFailsafe &&
         (action_ == FailsafeAction::kHold || action_ == FailsafeAction::kGoto || action_ == FailsafeAction::kSurface);
}

void ModeMachine::setMode(VehicleMode m, FailsafeAction a, double now_s, const std::string& why) {
  if (m == mode_ && a == action_) return;
  mode_ = m;
  action_ = m == VehicleMode::kFailsafe ? a : FailsafeAction::kNone;
  events_.push_back({now_s, "mode", label() + (why.empty() ? "" : " (" + why + ")")});
}

CommandResult ModeMachine::refuse(Refusal r, const std::string& field, const std::string& reason, const Command& c,
                                  double now_s) {
  CommandResult out;
  out.refusal = r;
  out.field = field;
  out.reason = reason;
  events_.push_back({now_s, "refusal", std::string(commandName(c.kind)) + " #" + std::to_string(c.sequence) + " from " +
                                           c.source + ": " + refusalName(r) + " (" + field + "): " + reason});
  return out;
}

bool ModeMachine::sequenceIsNew(const Command& c) {
  const auto key = std::make_pair(c.source, c.epoch);
  const auto it = last_sequence_.find(key);
  if (it != last_sequence_.end() && c.sequence <= it->second) return false;
  last_sequence_[key] = c.sequence;
  return true;
}

CommandResult ModeMachine::command(const Command& c, const ArmingInputs& checks, double now_s) {
  CommandResult ok;
  ok.applied = true;
  if (c.kind == CommandKind::kEstop) {
    // Never refused, whatever its sequence: a repeated E-stop is harmless.
    sequenceIsNew(c);
    if (mode_ != VehicleMode::kEstop) {
      events_.push_back({now_s, "failsafe", "estop: neutral output, latched until reset (from " + c.source + ")"});
      setMode(VehicleMode::kEstop, FailsafeAction::kNone, now_s, "estop from " + c.source);
    }
    heartbeat_armed_ = false;
    return ok;
  }
  if (!sequenceIsNew(c)) {
    if (c.kind == CommandKind::kHeartbeat) {
      // A stale heartbeat is dropped silently: refusing it with an event
      // would flood the log with every duplicate the link delivers.
      CommandResult quiet;
      quiet.refusal = Refusal::kStaleSequence;
      quiet.field = "sequence";
      return quiet;
    }
    const uint64_t last = last_sequence_[std::make_pair(c.source, c.epoch)];
    return refuse(Refusal::kStaleSequence, "sequence",
                  "sequence " + std::to_string(c.sequence) + " is not newer than " + std::to_string(last) +
                      " from this source",
                  c, now_s);
  }
  switch (c.kind) {
    case CommandKind::kHeartbeat:
      last_heartbeat_s_ = now_s;
      heartbeat_seen_ = true;
      if (mode_ == VehicleMode::kArmed || mode_ == VehicleMode::kFailsafe) heartbeat_armed_ = true;
      return ok;
    case CommandKind::kSetpoint:
      return ok;  // the box is checked by the caller (checkSetpoint)
    case CommandKind::kArm: {
      if (mode_ == VehicleMode::kEstop) {
        return refuse(Refusal::kEstopLatched, "vehicle_mode", "the E-stop is latched: reset first", c, now_s);
      }
      if (mode_ != VehicleMode::kDisarmed) return ok;  // already armed: nothing to do
      for (int t = 0; t < kTriggerCount; ++t) {
        if (active_[static_cast<size_t>(t)]) {
          return refuse(Refusal::kFailsafeActive, "failsafe",
                        std::string("the ") + triggerName(static_cast<Trigger>(t)) + " failsafe is latched", c, now_s);
        }
      }
      std::string field, reason;
      if (!armingChecksPass(checks, &field, &reason)) return refuse(Refusal::kArmingCheck, field, reason, c, now_s);
      bad_since_.fill(now_s);
      setMode(VehicleMode::kArmed, FailsafeAction::kNone, now_s, "arm from " + c.source);
      armed_edge_ = true;
      if (heartbeat_seen_) heartbeat_armed_ = true;
      return ok;
    }
    case CommandKind::kDisarm:
      if (mode_ == VehicleMode::kEstop) {
        return refuse(Refusal::kEstopLatched, "vehicle_mode", "the E-stop is latched: reset first", c, now_s);
      }
      setMode(VehicleMode::kDisarmed, FailsafeAction::kNone, now_s, "disarm from " + c.source);
      heartbeat_armed_ = false;
      return ok;
    case CommandKind::kReset:
      if (mode_ != VehicleMode::kEstop) {
        return refuse(Refusal::kNotInEstop, "vehicle_mode",
                      std::string("reset leaves ESTOP only; the vehicle is ") + label(), c, now_s);
      }
      // Latched failsafes whose condition is gone clear with the reset.
      for (int t = 0; t < kTriggerCount; ++t) {
        if (!was_bad_[static_cast<size_t>(t)]) active_[static_cast<size_t>(t)] = false;
      }
      setMode(VehicleMode::kDisarmed, FailsafeAction::kNone, now_s, "reset from " + c.source);
      return ok;
    case CommandKind::kEstop:
      break;
  }
  return ok;
}

void ModeMachine::update(const Conditions& c, double now_s) {
  const bool live = mode_ == VehicleMode::kArmed || mode_ == VehicleMode::kFailsafe;
  for (int i = 0; i < kTriggerCount; ++i) {
    const auto t = static_cast<size_t>(i);
    const FailsafeRule& rule = spec_.rules[t];
    bool bad = c.bad[t];
    double held = 0.0;
    if (static_cast<Trigger>(i) == Trigger::kLink) {
      // No heartbeat for the timeout, once one was seen while armed.
      bad = heartbeat_armed_ && now_s - last_heartbeat_s_ >= rule.timeout_s - 1e-9;
      held = bad ? rule.timeout_s : 0.0;
    } else {
      if (bad && !was_bad_[t]) bad_since_[t] = now_s;
      held = bad ? now_s - bad_since_[t] : 0.0;
    }
    was_bad_[t] = bad;
    if (!rule.enabled) continue;
    // 1e-9 s: sim times are sums of periods (5.1 - 3.1 < 2.0 in doubles).
    if (!active_[t] && live && bad && held >= rule.timeout_s - 1e-9) {
      active_[t] = true;
      events_.push_back({now_s, "failsafe", std::string(triggerName(static_cast<Trigger>(i))) + ": " +
                                                actionName(rule.action) + (rule.latched ? " (latched)" : "")});
    } else if (active_[t] && !bad && !rule.latched) {
      active_[t] = false;
      events_.push_back({now_s, "failsafe", std::string(triggerName(static_cast<Trigger>(i))) + ": cleared"});
    }
  }
  if (!live) return;
  FailsafeAction worst = FailsafeAction::kNone;
  for (int i = 0; i < kTriggerCount; ++i) {
    if (active_[static_cast<size_t>(i)]) worst = std::max(worst, spec_.rules[static_cast<size_t>(i)].action);
  }
  if (worst == FailsafeAction::kNone) {
    if (mode_ == VehicleMode::kFailsafe) {
      setMode(VehicleMode::kArmed, FailsafeAction::kNone, now_s, "every failsafe cleared: holding");
      hold_here_ = true;
    }
  } else if (worst == FailsafeAction::kDisarm) {
    setMode(VehicleMode::kDisarmed, FailsafeAction::kNone, now_s, "failsafe action disarm");
    heartbeat_armed_ = false;
  } else {
    setMode(VehicleMode::kFailsafe, worst, now_s, "");
  }
}

bool ModeMachine::takeHoldHere() {
  const bool h = hold_here_;
  hold_here_ = false;
  return h;
}

bool ModeMachine::takeArmed() {
  const bool a = armed_edge_;
  armed_edge_ = false;
  return a;
}

void ModeMachine::restore(VehicleMode mode, FailsafeAction action) {
  mode_ = mode;
  action_ = mode == VehicleMode::kFailsafe ? action : FailsafeAction::kNone;
  armed_edge_ = false;
}

std::vector<Event> ModeMachine::takeEvents() {
  std::vector<Event> out;
  out.swap(events_);
  return out;
}

}  // namespace holdfast::ops
