// The figures every run reports (architecture.md, "Results a run reports").
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/control/controller.h"

namespace holdfast::sim {

using control::ThrustVec;
using model::State;
using model::Vec6;

// One control period as the closed loop saw it.
struct StepRecord {
  long long step = 0;
  double t = 0.0;
  State x = State::Zero();           // state at the start of the period
  Vec6 eta_d = Vec6::Zero();
  Vec6 tau_e = Vec6::Zero();         // disturbance over the period, inertial
  control::CommandMode mode = control::CommandMode::kThrust;
  ThrustVec u_cmd;                   // what the controller commanded (thrust, before the allocator)
  ThrustVec u_applied;               // what the allocator applied
  Vec6 wrench = Vec6::Zero();        // secondary law's wrench
  control::ActiveLaw law = control::ActiveLaw::kSecondary;
  control::StepStatus status = control::StepStatus::kOk;
  bool optimizer = false;            // the configured law is an MPC
  bool solved = false;
  int iterations = 0;
  double cost = 0.0;
  double solve_ms = 0.0;             // Ceres' own time (optimisers), else 0
  double step_ms = 0.0;              // the whole controller step, wall clock
  double contraction_margin = 0.0;   // NaN when not applicable
  bool time_limit_hit = false;
  Vec6 disturbance_estimate = Vec6::Zero();
  std::vector<bool> healthy;
};

struct Tolerances {
  double position_m = 0.05;
  double angle_rad = 0.05;
};

struct Metrics {
  std::optional<double> settle_time_s;
  double final_pos_err_m = 0.0;
  double final_att_err_rad = 0.0;
  double iae_pos = 0.0;
  double iae_att = 0.0;
  double iae = 0.0;
  double thrust_impulse_ns = 0.0;
  double max_abs_u = 0.0;
  std::optional<double> solve_ms_p50;
  std::optional<double> solve_ms_p99;
  double step_ms_p50 = 0.0;
  double step_ms_p99 = 0.0;
  long long fallback_count = 0;
  long long deadline_misses = 0;
  long long dropped_messages = 0;
  double wall_s = 0.0;
  double realtime_factor = 0.0;
  double sim_s = 0.0;
  long long steps = 0;
  long long solver_time_limit_hits = 0;
};

// `final_state`: the state after the last period (the run's end).
Metrics computeMetrics(const std::vector<StepRecord>& steps, const State& final_state, double dt,
                       const Tolerances& tol, double wall_s);

double percentile(std::vector<double> v, double p);

}  // namespace holdfast::sim
