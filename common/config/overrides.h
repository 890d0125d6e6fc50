// Command-line overrides of the common fields (architecture.md,
// "Configuration"), applied to the merged configuration so that what a run
// records is what it ran. Errors name the flag and its value (ConfigError).
#pragma once

#include <optional>
#include <string>

#include "common/config/loader.h"

namespace holdfast::config {

struct RunOverrides {
  std::optional<std::string> controller;   // --controller pd|pid|mpc|lmpc|lbmpc
  std::optional<std::string> scenario;     // --scenario NAME
  std::optional<std::string> initial;      // --initial x,y,z,phi,theta,psi
  std::optional<std::string> setpoint;     // --setpoint x,y,z,phi,theta,psi
  std::optional<std::string> disturbance;  // --disturbance X,Y,Z,K,M,N (constant, inertial)
  std::optional<std::string> feedforward;  // --feedforward none|truth|observer
  std::optional<double> mass_scale;        // --mass-scale
  std::optional<double> damping_scale;     // --damping-scale
  std::optional<double> duration_s;        // --duration
  std::optional<double> deadline_ms;       // --deadline-ms (0: wait for the solver)
  std::optional<long long> seed;           // --seed (disturbance generator)
  std::optional<int> horizon;              // --horizon N
  std::optional<std::string> sensors;      // --sensors ideal|realistic
  std::optional<std::string> thrusters;    // --thrusters ideal|t200
};

// Selects the scenario (making it the default), applies the overrides and
// validates again. Throws ConfigError.
void applyOverrides(LoadedConfig* loaded, const RunOverrides& o);

// "a,b,c,..." with exactly n finite numbers; throws ConfigError naming `flag`.
std::vector<double> parseVector(const std::string& flag, const std::string& text, int n);

// --config FILE, else --profile NAME (default sasuv6), loaded and overridden.
LoadedConfig loadForRun(const std::string& config_file, const std::string& profile, const RunOverrides& o);

}  // namespace holdfast::config
