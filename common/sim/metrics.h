// The figures every run reports (architecture.md, "Results a run reports").
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/ops/vehicle_mode.h"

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
  // Navigation (issue #11): what the controller was given. Under sensors
  // "ideal" est is the truth and nav_cov zero.
  State est = State::Zero();
  bool nav_valid = true;
  int nav_health = 1;                       // nav::NavHealth
  Eigen::Matrix4d nav_cov = Eigen::Matrix4d::Zero();  // of (x, y, z, psi)
  long long nav_rejected = 0;               // measurements the gates refused so far
  ThrustVec esc_us;                         // thrust model t200: the ESC commands
  // Issue #12: the vehicle mode (ops::VehicleMode, ops::FailsafeAction) and
  // whether it allowed thrust; eta_d above is the reference the controller
  // was given, target where that reference was going.
  int vehicle_mode = 1;
  int failsafe_action = 0;
  bool thrust_allowed = true;
  Vec6 target = Vec6::Zero();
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
  long long no_navigation_steps = 0;        // zero thrust: no navigation estimate yet
  // Navigation and station keeping (issue #11), over the hold window
  // (t >= hold_start_s to the end); null where the run has none.
  bool realistic_sensors = false;
  std::optional<double> nav_err_h_rms_m, nav_err_h_p95_m, nav_err_depth_p95_m, nav_err_heading_p95_rad;
  std::optional<double> nav_nees_mean, nav_within_3sigma_frac;
  int nav_nees_dim = 4;                     // over (x, y, z, psi)
  long long nav_outliers_rejected = 0;
  std::optional<double> hold_err_h_rms_m, hold_err_h_p95_m, hold_err_depth_p95_m, hold_err_heading_p95_rad;
  std::optional<double> thrust_tv_per_s;
  std::optional<double> inject_max_err_h_m, inject_recovery_s;
  // Issue #12: what the supervisor did (filled by the caller: the closed
  // loop, or sil from its log).
  std::vector<ops::Event> events;
  std::string vehicle_mode_final;
};

// What the navigation and hold figures need besides the steps.
struct HoldWindow {
  double hold_start_s = 20.0;
  bool realistic_sensors = false;
  // The first injected fault, if any: [start, end) (end infinite: permanent).
  bool have_fault = false;
  double fault_start_s = 0.0, fault_end_s = 0.0;
};
// Fills the issue #11 figures of m from the steps.
void addNavigationMetrics(Metrics* m, const std::vector<StepRecord>& steps, double dt, const HoldWindow& w);

// `final_state`: the state after the last period (the run's end).
Metrics computeMetrics(const std::vector<StepRecord>& steps, const State& final_state, double dt,
                       const Tolerances& tol, double wall_s);

double percentile(std::vector<double> v, double p);

}  // namespace holdfast::sim
