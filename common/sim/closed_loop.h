// The closed loop in one process, lockstep: plant, disturbance generator,
// controller and allocator, in the same order and with the same classes the
// distributed SIL uses, so that `sim` and `sil` agree step for step.
//
// Per period k (t = k mu):
//   tau_E(k) from the generator; the controller gets x(k), eta_d, tau_E(k)
//   and the thrust applied over period k-1; the allocator limits its command;
//   the plant integrates x(k) -> x(k+1) under that thrust and tau_E(k).
#pragma once

#include <functional>
#include <vector>

#include "common/config/setup.h"
#include "common/control/allocator.h"
#include "common/model/plant.h"
#include "common/nav/eskf.h"
#include "common/nav/sensors.h"
#include "common/ops/vehicle_ops.h"
#include "common/sim/inject.h"
#include "common/sim/metrics.h"

namespace holdfast::sim {

// Everything a run needs, built from a validated configuration.
struct RunSetup {
  control::ControllerOptions controller;
  control::AllocatorOptions allocator;
  model::VehicleParams plant;
  model::PlantOptions plant_options;
  config::ScenarioSpec scenario;
  Tolerances tolerances;
  std::vector<Injection> injections;       // --inject, --fail-thruster
  std::vector<std::string> thruster_names;
  double u_max = 8.0;
  // Sensors and thrusters (issue #11): "ideal" gives the controller the
  // true state and the plant the commanded thrust.
  bool realistic_sensors = false;
  nav::SensorSuite sensors;
  nav::FilterOptions filter;
  std::vector<model::ThrusterSpec> esc;    // thrust model t200; empty: ideal
  // Modes, failsafes and guidance (issue #12).
  ops::VehicleOpsSpec vehicle_ops;
  std::string sensorSuite() const { return realistic_sensors ? "realistic" : "ideal"; }
  std::string thrusterModel() const { return esc.empty() ? "ideal" : "t200"; }
  HoldWindow holdWindow() const;
};

// From the merged config; the scenario is its default_scenario.
RunSetup makeRunSetup(const config::Config& c);

struct RunResult {
  std::vector<StepRecord> steps;
  State final_state = State::Zero();
  Metrics metrics;
  bool plant_failed = false;
  std::string plant_error;
  std::vector<ops::Event> events;   // mode changes, refusals, failsafes, injections
  std::string vehicle_mode_final = "DISARMED";
};

struct RunHooks {
  // Called every `progress_every` steps with (step, steps total).
  std::function<void(long long, long long)> progress;
  long long progress_every = 250;
  // Runs on the controller's worker before each solve (tests inject delays).
  std::function<void(long long)> solve_hook;
};

RunResult runClosedLoop(const RunSetup& setup, const RunHooks& hooks = {});

// The (x, y, z, psi) block of a navigation covariance of (eta, nu).
Eigen::Matrix4d navCov4(const nav::Cov12& c);
// Thruster faults due at step k (a failure starts, or a timed one ends);
// true when the health changed.
bool applyThrusterInjections(const std::vector<Injection>& injections, long long k, double dt, control::Allocator* allocator);
// Sensor outages for the sample that starts at t.
void applySensorInjections(const std::vector<Injection>& injections, double t, nav::SensorSimulator* sensors);

}  // namespace holdfast::sim
