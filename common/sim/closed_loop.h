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
#include "common/sim/metrics.h"

namespace holdfast::sim {

struct ThrusterFailure {
  int index = 0;
  double time_s = 0.0;
};

// "I@T": thruster I (0-based) fails at simulated time T s. Throws
// config::ConfigError naming the flag and the text.
ThrusterFailure parseThrusterFailure(const std::string& text, int thrusters);

// Everything a run needs, built from a validated configuration.
struct RunSetup {
  control::ControllerOptions controller;
  control::AllocatorOptions allocator;
  model::VehicleParams plant;
  model::PlantOptions plant_options;
  config::ScenarioSpec scenario;
  Tolerances tolerances;
  std::vector<ThrusterFailure> failures;
  std::vector<std::string> thruster_names;
  double u_max = 8.0;
};

// From the merged config; the scenario is its default_scenario.
RunSetup makeRunSetup(const config::Config& c);

struct RunResult {
  std::vector<StepRecord> steps;
  State final_state = State::Zero();
  Metrics metrics;
  bool plant_failed = false;
  std::string plant_error;
};

struct RunHooks {
  // Called every `progress_every` steps with (step, steps total).
  std::function<void(long long, long long)> progress;
  long long progress_every = 250;
  // Runs on the controller's worker before each solve (tests inject delays).
  std::function<void(long long)> solve_hook;
};

RunResult runClosedLoop(const RunSetup& setup, const RunHooks& hooks = {});

}  // namespace holdfast::sim
