// From a validated configuration to the plain structs the model and the
// controllers take (they never see Protobuf).
#pragma once

#include <string>
#include <vector>

#include "common/config/loader.h"
#include "common/control/allocator.h"
#include "common/control/controller.h"
#include "common/control/gains.h"
#include "common/model/allocation.h"
#include "common/model/disturbance.h"
#include "common/model/dynamics.h"
#include "common/model/thruster.h"
#include "common/nav/eskf.h"
#include "common/nav/sensors.h"
#include "common/ops/setpoint.h"
#include "common/ops/vehicle_mode.h"
#include "common/ops/vehicle_ops.h"

namespace holdfast::config {

struct Actuators {
  model::AllocMatrix allocation;  // S, 6 x n
  std::vector<std::string> names;
  bool from_geometry = true;      // false: typed in literally (profile `paper`)
  double max_thrust_n = 0.0;      // umax
  double slew_rate_n_per_s = 0.0;
  double rank_tolerance = 1e-9;
  double command_timeout_s = 0.06;
  // Thrust model "t200": an ESC command through each thruster's curve
  // (empty for "ideal"), and the per-thruster limits it implies.
  std::vector<model::ThrusterSpec> esc;
  model::ThrustVec lower_n, upper_n;  // thrust limits per thruster (ideal: -+max_thrust_n)
  bool t200() const { return !esc.empty(); }
  std::string thrusterModel() const { return t200() ? "t200" : "ideal"; }
  int count() const { return static_cast<int>(allocation.cols()); }
};

struct ScenarioSpec {
  std::string name;
  std::string description;
  model::Vec6 initial_eta = model::Vec6::Zero();
  model::Vec6 initial_nu = model::Vec6::Zero();
  model::Vec6 setpoint_eta = model::Vec6::Zero();
  model::DisturbanceParams disturbance;
  double mass_scale = 1.0;
  double damping_scale = 1.0;
  double duration_s = 60.0;
  double paper_lbmpc_settle_s = 0.0;  // 0: the paper gives no figure
  std::string paper_others_settle;
};

// The nominal vehicle from Tables 3 and 4 (what the controller's model uses,
// with its own restoring-force and kinematics switches).
model::VehicleParams nominalVehicle(const Config& c);
// The controller's prediction model.
model::VehicleParams controllerModel(const Config& c);
// The simulated vehicle for a scenario: nominal scaled by the model error,
// full kinematics (paper R1), restoring forces per plant.restoring_forces.
model::VehicleParams plantVehicle(const Config& c, const ScenarioSpec& s);

Actuators actuators(const Config& c);
// The allocator's limits, slew and thrust model.
control::AllocatorOptions allocatorOptions(const Config& c);
// The sensors (sensors.suite): false for "ideal", and for configs without a
// sensors block (logs from before issue #11).
bool realisticSensors(const Config& c);
std::string sensorSuiteName(const Config& c);
// control.mpc's solver this run uses: realistic_solver with the realistic
// sensors where it is set (paper E18), else solver.
const std::string& mpcSolverName(const Config& c);
// The realistic suite with the given seed; throws ConfigError when a rate or
// latency does not fit the plant's internal step.
nav::SensorSuite sensorSuite(const Config& c);
// The filter: the suite's noise figures and mounts, and navigation {}.
nav::FilterOptions filterOptions(const Config& c);
control::PidGains pidGains(const Config& c);
// Everything the controller needs, from the config (its kind from
// control.controller).
control::ControllerOptions controllerOptions(const Config& c);
// The deadline clock of a lockstep run (control.mpc.lockstep_deadline):
// modelled unless the config asks for the wall clock.
control::DeadlineClock lockstepDeadlineClock(const Config& c);

// The named scenario, or the config's default when name is empty. Throws
// ConfigError listing the scenarios that exist.
ScenarioSpec scenario(const Config& c, const std::string& name);
std::vector<std::string> scenarioNames(const Config& c);
// operations {}: throws ConfigError when the setpoint box is empty.
ops::OperationsSpec operations(const Config& c);
// The failsafe {} block (issue #12); ops::FailsafeSpec's defaults when it is absent.
ops::FailsafeSpec failsafe(const Config& c);
// The guidance {} block (off when absent).
ops::ReferenceLimits guidance(const Config& c);
// Everything the vehicle's supervisor needs: failsafe, operations, guidance.
ops::VehicleOpsSpec vehicleOps(const Config& c);

}  // namespace holdfast::config
