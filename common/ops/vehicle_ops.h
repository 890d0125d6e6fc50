// The vehicle's supervisor (issue #12): the mode machine, the failsafe
// conditions and actions, the setpoint and its reference model, applied once
// per control period. One piece of code for every loop that runs the
// controller (sim's closed loop, the controller service, replay), so that
// sim and sil agree step for step and a replay reproduces the modes.
// Pure: no DDS, files or clocks; times are arguments (sim time in lockstep,
// wall time in real time). docs/operations.md has the diagram and tables.
#pragma once

#include <string>
#include <vector>

#include "common/model/types.h"
#include "common/ops/reference_model.h"
#include "common/ops/setpoint.h"
#include "common/ops/vehicle_mode.h"

namespace holdfast::ops {

struct VehicleOpsSpec {
  FailsafeSpec failsafe;
  OperationsSpec operations;
  ReferenceLimits reference;
  // operations.start_armed: arm once, as soon as the arming checks pass (SIL);
  // never again after a disarm or an E-stop. False at sea.
  bool auto_arm = true;
  double depth_limit_m = 100.0;
  model::Vec3 geofence_min_m = model::Vec3::Constant(-1e4);
  model::Vec3 geofence_max_m = model::Vec3::Constant(1e4);
  model::Vec6 goto_pose = model::Vec6::Zero();
  double surface_rate_m_s = 0.25;
  double battery_min_v = 14.0;
  // The estimate is stale when older than this (arming check, nav trigger).
  double nav_stale_s = 0.5;
  // "At the surface": the surface action goes neutral above this depth.
  double surfaced_depth_m = 0.15;
};

// What the supervisor sees in one period.
struct OpsInput {
  double t_s = 0.0;
  model::Vec6 eta = model::Vec6::Zero();  // the estimate
  bool nav_valid = false;                  // the filter has an estimate
  bool nav_healthy = false;                // OK (not DEGRADED, UNHEALTHY, initialising)
  bool nav_lost = false;                   // UNHEALTHY, or no position aiding (DVL and fix stale)
  double nav_age_s = 0.0;                  // age of the estimate itself
  bool allocation_ok = true;               // the working thrusters span every controlled axis
  bool config_ok = true;
  bool have_health = false;                // a vehicle_health sample arrived
  bool leak = false;
  double battery_v = 0.0;
};

struct OpsOutput {
  VehicleMode mode = VehicleMode::kDisarmed;
  FailsafeAction action = FailsafeAction::kNone;
  std::string label;                         // vehicle_mode: ARMED, FAILSAFE(surface), ...
  bool thrust_allowed = false;               // false: neutral output, no integration, no solve
  model::Vec6 eta_ref = model::Vec6::Zero(); // the reference now
  model::Vec6 target = model::Vec6::Zero();  // where the reference goes
};

class VehicleOps {
 public:
  VehicleOps(const VehicleOpsSpec& spec, const model::Vec6& configured_setpoint, double dt);

  // An operator command (arm, disarm, estop, reset, heartbeat) at in.t_s.
  CommandResult command(const Command& c, const OpsInput& in);
  // A setpoint: the sequence check, then the operations box. Applied ones
  // become the active setpoint (the reference model takes it from there).
  CommandResult setpoint(const model::Vec6& eta_d, const Command& c, double t_s);
  // Once per period, after the period's commands.
  OpsOutput step(const OpsInput& in);
  // The MPC's preview of the reference over `stages` periods (stage 0: now).
  void preview(int stages, std::vector<model::Vec6>* out) const;

  // A restarted controller resumes the mode and setpoint that were in force
  // (from the allocator's status, and the setpoint topic's last sample).
  void restore(VehicleMode mode, FailsafeAction action, const model::Vec6& eta_now);
  // ...and the setpoint that was in use (already checked against the box).
  void restoreSetpoint(const model::Vec6& eta_d) { setpoint_ = eta_d; }
  // The allocator's first status came only after the start-up wait, this
  // controller already running in its configured mode. `heard` is that
  // status's mode (kEstop when the allocator's own latch is set). An E-stop
  // there is taken up, as an E-stop from "the allocator's latch" (its
  // event), so that the two latches agree and one reset clears both; any
  // other mode it reports is by now this controller's own echo and changes
  // nothing. True when it E-stopped.
  bool lateAllocatorStatus(VehicleMode heard, const OpsInput& in);

  std::vector<Event> takeEvents();
  const model::Vec6& activeSetpoint() const { return setpoint_; }
  const ModeMachine& machine() const { return machine_; }
  const CommandResult& lastRefusal() const { return last_refusal_; }

 private:
  ArmingInputs armingInputs(const OpsInput& in) const;
  Conditions conditions(const OpsInput& in) const;

  VehicleOpsSpec spec_;
  double dt_;
  ModeMachine machine_;
  ReferenceModel reference_;
  model::Vec6 setpoint_;
  model::Vec6 target_;
  bool auto_arm_pending_;
  uint64_t auto_sequence_ = 0;
  // The surface action: where it started and whether it is at the top.
  bool surfacing_ = false;
  double surface_t0_ = 0.0;
  model::Vec6 surface_from_ = model::Vec6::Zero();
  bool surfaced_ = false;
  bool first_step_ = true;
  FailsafeAction prev_action_ = FailsafeAction::kNone;
  CommandResult last_refusal_;
  std::vector<Event> events_;
};

// "estop", "arm", ... -> CommandKind (false for anything else).
bool parseCommandKind(const std::string& text, CommandKind* out);

}  // namespace holdfast::ops
