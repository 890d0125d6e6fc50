// `holdfast config check`: the checks the paper states (paper-notes.md,
// "Checks the paper states"), computed for one configuration and scenario.
#pragma once

#include <string>
#include <vector>

#include "common/config/loader.h"
#include "common/config/setup.h"

namespace holdfast::config {

struct ConfigCheck {
  std::string file;
  std::string scenario;
  int thrusters = 0;
  // Issue #11: the sensor suite and thrust model, as a JSON object and as
  // text lines (rates, noise, latencies, the filter's gates and timeouts,
  // the thrust limits).
  std::string sensors = "ideal", thrust_model = "ideal";
  std::string navigation_json = "{}";
  std::string navigation_text;
  bool allocation_from_geometry = true;
  // P-5 and (26)-(28)
  int rank_s = 0;
  int rank_sst = 0;
  std::vector<double> singular_values;
  double condition_number = 0.0;
  model::Vec6 max_axis_force = model::Vec6::Zero();  // u_max sum_j |S_ij|
  model::PinvMatrix pinv;
  double j_plus = 0.0;   // ||S^+||_inf
  double tau_max = 0.0;  // u_max / J+: largest ||tau||_inf always allocatable (27)
  double u_max = 0.0;
  // Assumption 2 (30)
  bool plant_restoring_forces = true;
  double g_bar = 0.0;           // ||g||_inf bound of the plant as configured
  double g_bar_physical = 0.0;  // from B, G and the centre of gravity, whatever the switch
  // Theorem 1 (31), paper's sqrt(2) form and the 3D sqrt(3) form (paper E13)
  control::PidGains gains;
  std::string gain_mode;
  double kp_bar = 0.0, kd_bar = 0.0, ki_bar = 0.0;
  double theorem1_lhs = 0.0, theorem1_rhs = 0.0, theorem1_margin = 0.0;
  double theorem1_lhs_3d = 0.0, theorem1_rhs_3d = 0.0, theorem1_margin_3d = 0.0;
  // Region of attraction (40)
  double roa_radius = 0.0;
  double roa_radius_3d = 0.0;
  double start_error_norm = 0.0;
  bool start_inside_roa = false;
  // Minimum time from the scenario's start to its setpoint.
  model::Vec6 external_force = model::Vec6::Zero();       // current - g at the start, inertial
  model::Vec6 external_force_body = model::Vec6::Zero();  // the same in the body frame
  model::Vec6 axis_distance = model::Vec6::Zero();
  model::Vec6 min_time_axis_s = model::Vec6::Zero();  // (a) per axis, no turning
  double min_time_bound_s = 0.0;                      // max of (a)
  double translation_distance_m = 0.0;
  double max_translational_force_n = 0.0;
  double lower_bound_turning_s = 0.0;                 // (b)
  // The work the scenario implies, and its limits (issue #16).
  RunWork work;
  // Why the configuration cannot work as configured (exit 1); empty when usable.
  std::vector<std::string> problems;
  std::vector<std::string> notes;
};

ConfigCheck checkConfig(const LoadedConfig& loaded, const std::string& scenario_name);

std::string toText(const ConfigCheck& c);
std::string toJson(const ConfigCheck& c);

}  // namespace holdfast::config
