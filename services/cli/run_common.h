// What `sim`, `compare` and (later) `sil` share: the scenario flags, the run
// directory and the plot.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "common/config/overrides.h"
#include "common/sim/closed_loop.h"

namespace holdfast::cli {

struct RunFlags {
  std::string config_file;
  std::string profile = "sasuv6";
  config::RunOverrides overrides;
  bool json = false;
  bool no_plot = false;
  std::string csv;
  std::vector<std::string> failures;  // --fail-thruster I@T
};

// --config --profile --controller --scenario --initial --setpoint --disturbance
// --mass-scale --damping-scale --duration --feedforward --deadline-ms --seed
// --horizon --json --no-plot --csv
void addRunFlags(CLI::App* app, RunFlags* f);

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
bool writeText(const std::string& path, const std::string& text);

}  // namespace holdfast::cli
