// What `sim`, `compare` and (later) `sil` share: the scenario flags, the run
// directory and the plot.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "common/config/overrides.h"
#include "common/config/loader.h"
#include "common/sim/closed_loop.h"
#include "common/sim/report.h"

namespace holdfast::cli {

struct RunFlags {
  std::string config_file;
  std::string profile = "sasuv6";
  config::RunOverrides overrides;
  bool json = false;
  bool no_plot = false;
  std::string csv;
  std::vector<std::string> failures;  // --fail-thruster I@T
  std::vector<std::string> injections;  // --inject KIND@T[+DURATION]
};

// The run's faults from --fail-thruster and --inject; throws ConfigError.
// --fail-thruster and --inject for this run; a sensor fault (dvl, fix,
// depth, imu, fix_outliers, nav) needs the realistic sensor suite.
std::vector<sim::Injection> parseInjections(const RunFlags& f, const sim::RunSetup& setup);

// --config --profile --controller --scenario --initial --setpoint --disturbance
// --mass-scale --damping-scale --duration --feedforward --deadline-ms --seed
// --horizon --json --no-plot --csv
void addRunFlags(CLI::App* app, RunFlags* f);

// What a run reports about itself (sim and sil): a new run id with this
// prefix, the config and profile as given, scenario, controller, thrusters.
sim::RunInfo runInfo(const std::string& prefix, const RunFlags& f, const config::LoadedConfig& lc,
                     const sim::RunSetup& setup);

// $HOLDFAST_RUNS_DIR, else <source>/runs.
std::string runsDirectory();
// "<prefix>-YYYYmmddTHHMMSS-xxxxxx", random per run.
std::string newRunId(const std::string& prefix);
// Creates runs/<id>/ and returns it.
std::string makeRunDir(const std::string& id);
// tools/plot_run.py CSV SUMMARY OUT.png; returns false (and says why) on failure.
bool plotRun(const std::string& csv, const std::string& summary_json, const std::string& png);
std::string pythonInterpreter();
std::string sourcePath(const std::string& rel);
// The whole text to `path`; throws holdfast::WriteError naming the file
// (main() makes that exit 1).
void writeText(const std::string& path, const std::string& text);
// sim::writeCsv to `path`, the same way.
void writeCsvFile(const std::string& path, const std::vector<sim::StepRecord>& steps,
                  const std::vector<std::string>& thruster_names);

}  // namespace holdfast::cli
