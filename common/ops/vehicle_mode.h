// The vehicle's operating mode and its failsafes (issue #12), as one pure
// state machine: commands and monitored conditions in, the mode, the action
// to take and the events to publish out. No DDS, files or clocks: times are
// arguments (sim time in lockstep, wall time in real time; the caller
// decides). The controller applies it and the allocator enforces it again
// (docs/operations.md has the diagram and the failsafe table).
//
//            arm (checks pass)             trigger for its timeout
//   DISARMED ─────────────────► ARMED ───────────────────────────► FAILSAFE(action)
//      ▲  ◄──────── disarm ───────┘  ◄── every trigger cleared ─────┘  (hold again)
//      │                                                                 │
//      └── reset ── ESTOP ◄──────────── estop (from any mode) ───────────┘
//
// The action "disarm" ends in DISARMED; a failsafe never re-arms a vehicle.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace holdfast::ops {

enum class VehicleMode { kDisarmed = 0, kArmed = 1, kEstop = 2, kFailsafe = 3 };

// In order of severity: when failsafes stack, the larger one wins.
enum class FailsafeAction { kNone = 0, kHold = 1, kGoto = 2, kSurface = 3, kDisarm = 4 };

enum class Trigger { kLink = 0, kNav, kDepth, kGeofence, kLeak, kBattery };
inline constexpr int kTriggerCount = 6;

enum class CommandKind { kArm, kDisarm, kEstop, kReset, kHeartbeat, kSetpoint };

const char* modeName(VehicleMode m);         // "DISARMED", "ARMED", "ESTOP", "FAILSAFE"
std::string modeLabel(VehicleMode m, FailsafeAction a);  // "FAILSAFE(surface)" or the mode name
const char* actionName(FailsafeAction a);    // "none", "hold", "goto", "surface", "disarm"
const char* triggerName(Trigger t);          // "link", "nav", "depth", "geofence", "leak", "battery"
const char* commandName(CommandKind k);      // "arm", "disarm", ...
bool parseAction(const std::string& text, FailsafeAction* out);

struct FailsafeRule {
  bool enabled = true;
  double timeout_s = 0.0;  // the condition must hold this long before the action
  FailsafeAction action = FailsafeAction::kHold;
  bool latched = false;    // stays active after the condition clears (leak, battery)
};

struct FailsafeSpec {
  // Indexed by Trigger. Defaults: ArduSub's FS_GCS_TIMEOUT 5 s for the link.
  std::array<FailsafeRule, kTriggerCount> rules{{
      {true, 5.0, FailsafeAction::kHold, false},     // link
      {true, 2.0, FailsafeAction::kSurface, false},  // nav
      {true, 0.0, FailsafeAction::kSurface, false},  // depth
      {true, 0.0, FailsafeAction::kHold, false},     // geofence
      {true, 0.0, FailsafeAction::kSurface, true},   // leak
      {true, 5.0, FailsafeAction::kSurface, true},   // battery
  }};
};

// What the arming checks look at, each with its own refusal.
struct ArmingInputs {
  bool nav_healthy = false;     // the filter is HEALTHY (not DEGRADED/LOST/initialising)
  bool nav_fresh = false;       // its estimate is newer than its timeout
  bool allocation_ok = false;   // the working thrusters still span every controlled DOF
  bool config_ok = false;       // the config check passed
  bool setpoint_in_box = false; // the active setpoint is inside operations' box
};

// The monitored conditions, true when the condition is bad now.
struct Conditions {
  std::array<bool, kTriggerCount> bad{};
};

struct Command {
  CommandKind kind = CommandKind::kHeartbeat;
  std::string source;   // the sender's identity
  uint64_t epoch = 0;   // the sender's boot epoch: a restarted tool is a new source
  uint64_t sequence = 0;
};

enum class Refusal {
  kNone = 0,
  kStaleSequence,   // field "sequence": not newer than the last from its source
  kArmingCheck,     // field: the check that failed
  kEstopLatched,    // field "vehicle_mode": only reset leaves ESTOP
  kNotInEstop,      // field "vehicle_mode": reset outside ESTOP
  kFailsafeActive,  // field "failsafe": cannot arm while a latched one is active
  kOutOfBox,        // field "setpoint": outside the operations box or tilt limit
  kUnknownCommand,  // field "kind": not arm, disarm, estop, reset or heartbeat
};
const char* refusalName(Refusal r);

struct Event {
  double t_s = 0.0;
  std::string kind;    // "mode", "refusal", "failsafe"
  std::string detail;
};

struct CommandResult {
  bool applied = false;
  Refusal refusal = Refusal::kNone;
  std::string field;   // what was wrong (the sequence, the arming check, the mode)
  std::string reason;  // a sentence for the operator
};

class ModeMachine {
 public:
  ModeMachine(const FailsafeSpec& spec, bool start_armed);

  // An operator command at time now_s. Heartbeats and setpoints pass the
  // sequence check only; arm also runs the arming checks. A repeated or
  // stale E-stop is never refused.
  CommandResult command(const Command& c, const ArmingInputs& checks, double now_s);

  // Once per control period: the conditions now. A trigger fires when its
  // condition has held for the rule's timeout while armed (or in failsafe),
  // and clears when the condition does (latched ones never clear).
  void update(const Conditions& c, double now_s);

  // The link trigger trips only after a heartbeat was seen while armed.
  bool heartbeatSeenWhileArmed() const { return heartbeat_armed_; }

  VehicleMode mode() const { return mode_; }
  FailsafeAction action() const { return action_; }
  std::string label() const { return modeLabel(mode_, action_); }
  // Thrust may be commanded: ARMED, or a failsafe whose action needs it.
  bool thrustAllowed() const;
  bool triggerActive(Trigger t) const { return active_[static_cast<size_t>(t)]; }
  // Set when a failsafe cleared and the vehicle went back to holding: the
  // caller holds the current estimated pose (not a mission, not the old
  // setpoint a surface action left behind). Cleared by takeHoldHere().
  bool takeHoldHere();
  // Set on each transition into ARMED from DISARMED: the caller restarts
  // its reference at the current estimate, so arming never commands a step.
  bool takeArmed();
  std::vector<Event> takeEvents();
  // A restarted controller takes up the mode that was in force (what the
  // allocator last heard); no event, no arming checks.
  void restore(VehicleMode mode, FailsafeAction action);

 private:
  void setMode(VehicleMode m, FailsafeAction a, double now_s, const std::string& why);
  CommandResult refuse(Refusal r, const std::string& field, const std::string& reason, const Command& c, double now_s);
  bool sequenceIsNew(const Command& c);

  FailsafeSpec spec_;
  VehicleMode mode_;
  FailsafeAction action_ = FailsafeAction::kNone;
  std::array<bool, kTriggerCount> active_{};
  std::array<double, kTriggerCount> bad_since_{};
  std::array<bool, kTriggerCount> was_bad_{};
  std::map<std::pair<std::string, uint64_t>, uint64_t> last_sequence_;
  bool heartbeat_armed_ = false;
  bool heartbeat_seen_ = false;
  double last_heartbeat_s_ = 0.0;
  bool hold_here_ = false;
  bool armed_edge_ = false;
  std::vector<Event> events_;
};

// The arming checks in order; the first that fails names its field.
bool armingChecksPass(const ArmingInputs& in, std::string* field, std::string* reason);

}  // namespace holdfast::ops
