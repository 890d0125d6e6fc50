// holdfast sim: the closed loop in one process, lockstep.
#include <cstdio>
#include <fstream>
#include <iostream>

#include "common/config/check.h"
#include "common/config/setup.h"
#include "common/sim/closed_loop.h"
#include "common/sim/report.h"
#include "services/cli/commands.h"
#include "services/cli/run_common.h"

namespace holdfast::cli {

namespace {

int runSim(const RunFlags& f) {
  config::LoadedConfig lc;
  sim::RunSetup setup;
  try {
    lc = config::loadForRun(f.config_file, f.profile, f.overrides);
    setup = sim::makeRunSetup(lc.merged);
    setup.injections = parseInjections(f, setup);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "holdfast sim: %s\n", e.what());
    return 2;
  }
  const config::Config& c = lc.merged;
  sim::RunInfo info = runInfo("sim", f, lc, setup);
  const config::ConfigCheck check = config::checkConfig(lc, "");
  for (const auto& p : check.problems) std::fprintf(stderr, "holdfast sim: warning: %s\n", p.c_str());

  sim::RunHooks hooks;
  hooks.progress = [&](long long k, long long total) {
    std::fprintf(stderr, "\rholdfast sim: %s %s %5.1f / %.1f s", info.controller.c_str(), info.scenario.c_str(),
                 static_cast<double>(k) * c.control().sample_period_s(),
                 static_cast<double>(total) * c.control().sample_period_s());
    std::fflush(stderr);
  };
  const sim::RunResult r = sim::runClosedLoop(setup, hooks);
  std::fprintf(stderr, "\n");
  if (r.plant_failed) std::fprintf(stderr, "holdfast sim: %s\n", r.plant_error.c_str());

  const std::string dir = makeRunDir(info.run_id);
  info.output_dir = dir;
  const std::string csv = dir + "/sim.csv", summary = dir + "/summary.json";
  writeCsvFile(csv, r.steps, setup.thruster_names);
  if (!f.csv.empty()) writeCsvFile(f.csv, r.steps, setup.thruster_names);
  writeText(dir + "/config.pbtxt", lc.mergedText());
  const std::string json = sim::summaryJson(info, r.metrics);
  writeText(summary, json + "\n");
  if (!f.no_plot) plotRun(csv, summary, dir + "/plot.png");
  if (f.json) {
    std::cout << json << "\n";
  } else {
    std::cout << sim::summaryText(info, r.metrics);
  }
  std::fprintf(stderr, "holdfast sim: wrote %s (sim.csv, summary.json%s)\n", dir.c_str(), f.no_plot ? "" : ", plot.png");
  return r.plant_failed ? 1 : 0;
}

}  // namespace

void addSimCommand(CLI::App& root, std::vector<Command>& out) {
  auto flags = std::make_shared<RunFlags>();
  CLI::App* sim = root.add_subcommand(
      "sim", "The closed loop in one process (plant, disturbance, controller, allocator), lockstep. Writes "
             "runs/<run id>/ (sim.csv, summary.json, plot.png) and prints the summary.");
  addRunFlags(sim, flags.get());
  out.push_back({sim, [flags] { return runSim(*flags); }});
}

}  // namespace holdfast::cli
