#include "services/cli/run_common.h"

#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <random>

#include "common/config/setup.h"
#include "common/util/install_layout.h"
#include "common/util/output_file.h"

namespace holdfast::cli {

namespace {

template <typename T>
void optionalNumber(CLI::App* app, const std::string& name, std::optional<T>* out, const std::string& help) {
  app->add_option_function<T>(name, [out](const T& v) { *out = v; }, help);
}

void optionalString(CLI::App* app, const std::string& name, std::optional<std::string>* out, const std::string& help) {
  app->add_option_function<std::string>(name, [out](const std::string& v) { *out = v; }, help);
}

}  // namespace

void addRunFlags(CLI::App* app, RunFlags* f) {
  app->add_option("--config", f->config_file, "Configuration file (default: the --profile)");
  app->add_option("--profile", f->profile, "Profile under deploy/config/")->capture_default_str();
  auto& o = f->overrides;
  optionalString(app, "--controller", &o.controller, "pd | pid | mpc | lmpc | lbmpc");
  optionalString(app, "--scenario", &o.scenario, "nominal | moderate | heavy (or any in the config)");
  optionalString(app, "--initial", &o.initial, "Start pose x,y,z,phi,theta,psi (m, rad); starts at rest");
  optionalString(app, "--setpoint", &o.setpoint, "Setpoint x,y,z,phi,theta,psi (m, rad)");
  optionalString(app, "--disturbance", &o.disturbance, "Constant current X,Y,Z,K,M,N (N, N m, inertial)");
  optionalString(app, "--feedforward", &o.feedforward, "none | truth | observer");
  optionalNumber(app, "--mass-scale", &o.mass_scale, "Plant M = this x the model's (model error)");
  optionalNumber(app, "--damping-scale", &o.damping_scale, "Plant D = this x the model's");
  optionalNumber(app, "--duration", &o.duration_s, "Simulated seconds (default: the scenario's, 60)");
  optionalNumber(app, "--deadline-ms", &o.deadline_ms, "Watchdog deadline from state receipt; 0 waits");
  optionalNumber(app, "--seed", &o.seed, "Seed of the disturbance generator");
  optionalNumber(app, "--horizon", &o.horizon, "MPC horizon N");
  app->add_flag("--json", f->json, "Print the summary as one JSON object (progress goes to stderr)");
  app->add_flag("--no-plot", f->no_plot, "Skip the PNG plot");
  app->add_option("--csv", f->csv, "Also write the per-step CSV here");
  app->add_option("--fail-thruster", f->failures, "Kill thruster I at simulated time T s: I@T (repeatable; = --inject thruster:I@T)");
  app->add_option("--inject", f->injections,
                  "A fault: KIND@T[+DURATION], KIND dvl, fix, depth, imu (the sensor goes silent), fix_outliers, thruster:I, "
                  "link (the operator heartbeat stops), nav (DVL and fix stop), leak, battery or estop; "
                  "permanent without +DURATION (repeatable)");
  optionalString(app, "--sensors", &o.sensors, "ideal | realistic (default: the profile's)");
  optionalString(app, "--thrusters", &o.thrusters, "ideal | t200 (default: the profile's)");
}

std::vector<sim::Injection> parseInjections(const RunFlags& f, const sim::RunSetup& setup) {
  const int thrusters = static_cast<int>(setup.allocator.s.cols());
  std::vector<sim::Injection> out;
  for (const auto& t : f.failures) out.push_back(sim::parseThrusterFailureFlag(t, thrusters));
  for (const auto& t : f.injections) {
    out.push_back(sim::parseInjection(t, thrusters));
    if (out.back().sensorFault() && !setup.realistic_sensors) {
      throw config::ConfigError("command line --inject = '" + t + "': a sensor fault needs --sensors realistic (the "
                                "ideal suite gives the controller the true state: there is no sensor to silence)");
    }
  }
  return out;
}

std::string sourcePath(const std::string& rel) { return util::dataPath(rel); }

sim::RunInfo runInfo(const std::string& prefix, const RunFlags& f, const config::LoadedConfig& lc,
                     const sim::RunSetup& setup) {
  const config::Config& c = lc.merged;
  sim::RunInfo info;
  info.run_id = newRunId(prefix);
  info.config_file = lc.file();
  info.profile = f.config_file.empty() ? f.profile : lc.file();
  info.scenario = setup.scenario.name;
  info.controller = c.control().controller();
  info.feedforward = c.control().secondary_law().disturbance_feedforward();
  info.horizon = c.control().mpc().horizon();
  info.u_max = setup.u_max;
  info.u_min = setup.allocator.lower_n.size() > 0 ? setup.allocator.lower_n.minCoeff() : -setup.u_max;
  if (setup.allocator.upper_n.size() > 0) info.u_max = setup.allocator.upper_n.maxCoeff();
  info.thruster_names = setup.thruster_names;
  info.paper_lbmpc_settle_s = setup.scenario.paper_lbmpc_settle_s;
  info.sensors = setup.sensorSuite();
  info.thrusters = setup.thrusterModel();
  const std::string& law = info.controller;
  if (law == "mpc" || law == "lmpc" || law == "lbmpc") info.solver = config::mpcSolverName(c);
  for (const auto& in : setup.injections) info.injections.push_back(in.text);
  return info;
}

std::string runsDirectory() {
  return util::runsDirectory();
}

std::string newRunId(const std::string& prefix) {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char ts[32];
  std::strftime(ts, sizeof ts, "%Y%m%dT%H%M%S", &tm);
  std::random_device rd;
  char id[96];
  std::snprintf(id, sizeof id, "%s-%s-%06x", prefix.c_str(), ts, rd() & 0xffffffu);
  return id;
}

std::string makeRunDir(const std::string& id) {
  const std::filesystem::path dir = std::filesystem::path(runsDirectory()) / id;
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string pythonInterpreter() {
  if (const char* e = std::getenv("HOLDFAST_PYTHON"); e != nullptr && *e) return e;
  return "/usr/bin/python3";  // Debian's, with python3-matplotlib (toolchain-notes.md)
}

void writeText(const std::string& path, const std::string& text) { writeFile(path, text); }

void writeCsvFile(const std::string& path, const std::vector<sim::StepRecord>& steps,
                  const std::vector<std::string>& thruster_names) {
  OutputFile out(path);
  sim::writeCsv(out.stream(), steps, thruster_names);
  out.commit();
}

bool plotRun(const std::string& csv, const std::string& summary_json, const std::string& png) {
  const std::string cmd = "'" + pythonInterpreter() + "' '" + sourcePath("tools/plot_run.py") + "' '" + csv + "' '" +
                          summary_json + "' '" + png + "'";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::fprintf(stderr, "holdfast: the plot failed (%s exited %d); the CSV is at %s\n", "tools/plot_run.py",
                 WIFEXITED(rc) ? WEXITSTATUS(rc) : rc, csv.c_str());
    return false;
  }
  return true;
}

}  // namespace holdfast::cli
