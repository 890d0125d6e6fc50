// holdfast compare: the paper's three experiments (4.2) for all five
// controllers, with the paper's feedforward (none) and the default
// (observer); a Markdown and CSV table with the paper's claims beside ours,
// and plots like the paper's Figures 3-14.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "common/config/check.h"
#include "common/config/overrides.h"
#include "common/sim/closed_loop.h"
#include "common/sim/report.h"
#include "common/util/output_file.h"
#include "services/cli/commands.h"
#include "services/cli/run_common.h"

namespace holdfast::cli {

namespace {

struct CompareFlags {
  std::string config_file;
  std::string profile = "sasuv6";
  std::vector<std::string> scenarios{"nominal", "moderate", "heavy"};
  std::vector<std::string> controllers{"pd", "pid", "mpc", "lmpc", "lbmpc"};
  std::vector<std::string> feedforwards{"none", "observer"};
  // ideal: the paper's table (true state, thrust as commanded); realistic:
  // the same under the realistic sensors and T200 thrusters (issue #11).
  std::vector<std::string> suites{"ideal", "realistic"};
  std::optional<double> duration_s;
  bool no_plot = false;
};

struct Row {
  std::string suite, scenario, feedforward, controller;
  sim::Metrics m;
  double paper_lbmpc = 0.0;
  std::string paper_others;
  double bound_no_turn = 0.0, bound_turning = 0.0;
  std::string csv;
  bool plant_failed = false;
};

std::string fmt(double v, int prec = 2) {
  if (!std::isfinite(v)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

std::string fmtOpt(const std::optional<double>& v, int prec = 2) { return v ? fmt(*v, prec) : "never"; }

std::string paperClaim(const Row& r) {
  if (r.controller == "lbmpc") return r.paper_lbmpc > 0 ? "within " + fmt(r.paper_lbmpc, 0) + " s" : "-";
  if (r.controller == "pid") return "(not in the paper)";
  return r.paper_others.empty() ? "-" : r.paper_others;
}

int runCompare(const CompareFlags& f) {
  const std::string id = newRunId("compare");
  std::vector<Row> rows;
  size_t total = 0;
  // Load and check everything first: a bad flag or config stops before any run.
  struct Plan {
    Row row;
    sim::RunSetup setup;
  };
  std::vector<Plan> plans;
  std::string notes;  // what the configuration can and cannot do, per scenario
  std::vector<std::string> suites;
  try {
    for (const auto& suite : f.suites) {
      if (suite != "ideal" && suite != "realistic") throw config::ConfigError("--suites: '" + suite + "' is not ideal or realistic");
      config::RunOverrides probe;
      const config::LoadedConfig lc = config::loadForRun(f.config_file, f.profile, probe);
      if (suite == "realistic" && !(lc.merged.sensors().has_realistic() && lc.merged.actuation().has_t200())) {
        notes += "- The realistic table is left out: this configuration has no sensors.realistic or actuation.t200.\n";
        continue;
      }
      suites.push_back(suite);
    }
    for (const auto& suite : suites) {
    for (const auto& sc : f.scenarios) {
      config::RunOverrides base;
      base.scenario = sc;
      base.duration_s = f.duration_s;
      base.sensors = suite;
      base.thrusters = suite == "ideal" ? "ideal" : "t200";
      const config::LoadedConfig lc0 = config::loadForRun(f.config_file, f.profile, base);
      const config::ConfigCheck check = config::checkConfig(lc0, sc);
      for (const auto& ff : f.feedforwards) {
        for (const auto& ctl : f.controllers) {
          config::RunOverrides o = base;
          o.controller = ctl;
          o.feedforward = ff;
          const config::LoadedConfig lc = config::loadForRun(f.config_file, f.profile, o);
          Plan p;
          p.setup = sim::makeRunSetup(lc.merged);
          p.row.suite = suite;
          p.row.suite = suite;
          p.row.scenario = sc;
          p.row.feedforward = ff;
          p.row.controller = ctl;
          p.row.paper_lbmpc = p.setup.scenario.paper_lbmpc_settle_s;
          p.row.paper_others = p.setup.scenario.paper_others_settle;
          p.row.bound_no_turn = check.min_time_bound_s;
          p.row.bound_turning = check.lower_bound_turning_s;
          plans.push_back(std::move(p));
        }
      }
      if (suite != suites.front()) continue;  // the configuration's notes, once
      for (const auto& prob : check.problems) {
        std::fprintf(stderr, "holdfast compare: warning (%s): %s\n", sc.c_str(), prob.c_str());
        notes += "- " + sc + ": " + prob + "\n";
      }
      // Can the thrusters hold station against this scenario's current at all?
      const char* axes[6] = {"surge", "sway", "heave", "roll", "pitch", "yaw"};
      std::string short_axes;
      for (int i = 0; i < 6; ++i) {
        if (std::abs(check.external_force_body(i)) > check.max_axis_force(i)) {
          short_axes += std::string(short_axes.empty() ? "" : ", ") + axes[i] + " (needs " +
                        fmt(std::abs(check.external_force_body(i))) + ", has " + fmt(check.max_axis_force(i)) + ")";
        }
      }
      if (!short_axes.empty()) {
        notes += "- " + sc + ": the thrusters cannot hold station against the current and net buoyancy here: " +
                 short_axes + " N or N m, body frame at the start attitude; no controller can hold that attitude there.\n";
      }
    }
    }
    total = plans.size();
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "holdfast compare: %s\n", e.what());
    return 2;
  }

  const std::string dir = makeRunDir(id);
  std::filesystem::create_directories(dir + "/runs");
  size_t k = 0;
  for (auto& p : plans) {
    ++k;
    std::fprintf(stderr, "\rholdfast compare: [%2zu/%zu] %-9s %-8s %-8s %-6s ...            ", k, total, p.row.suite.c_str(), p.row.scenario.c_str(),
                 p.row.feedforward.c_str(), p.row.controller.c_str());
    std::fflush(stderr);
    const sim::RunResult r = sim::runClosedLoop(p.setup);
    p.row.m = r.metrics;
    p.row.plant_failed = r.plant_failed;
    p.row.csv = dir + "/runs/" + p.row.suite + "-" + p.row.scenario + "-" + p.row.feedforward + "-" + p.row.controller + ".csv";
    writeCsvFile(p.row.csv, r.steps, p.setup.thruster_names);
    std::fprintf(stderr, "\rholdfast compare: [%2zu/%zu] %-9s %-8s %-8s %-6s settle %-7s iae %-7s fallbacks %lld\n", k, total,
                 p.row.suite.c_str(), p.row.scenario.c_str(), p.row.feedforward.c_str(), p.row.controller.c_str(),
                 fmtOpt(r.metrics.settle_time_s).c_str(), fmt(r.metrics.iae).c_str(), r.metrics.fallback_count);
    rows.push_back(p.row);
  }

  // CSV
  {
    OutputFile file(dir + "/compare.csv");
    std::ostream& csv = file.stream();
    csv << "suite,scenario,feedforward,controller,settle_time_s,paper_claim,settle_over_min_time_bound,"
           "settle_over_lower_bound_turning,final_pos_err_m,final_att_err_rad,iae,iae_pos,iae_att,"
           "thrust_impulse_ns,max_abs_u,fallback_count,deadline_misses,solve_ms_p50,solve_ms_p99,"
           "hold_err_h_p95_m,nav_err_h_p95_m,thrust_tv_per_s,run_csv\n";
    for (const auto& r : rows) {
      const double st = r.m.settle_time_s.value_or(NAN);
      csv << r.suite << "," << r.scenario << "," << r.feedforward << "," << r.controller << "," << fmtOpt(r.m.settle_time_s, 3) << ",\""
          << paperClaim(r) << "\"," << fmt(st / r.bound_no_turn, 3) << "," << fmt(st / r.bound_turning, 3) << ","
          << fmt(r.m.final_pos_err_m, 5) << "," << fmt(r.m.final_att_err_rad, 5) << "," << fmt(r.m.iae, 3) << ","
          << fmt(r.m.iae_pos, 3) << "," << fmt(r.m.iae_att, 3) << "," << fmt(r.m.thrust_impulse_ns, 2) << ","
          << fmt(r.m.max_abs_u, 4) << "," << r.m.fallback_count << "," << r.m.deadline_misses << ","
          << (r.m.solve_ms_p50 ? fmt(*r.m.solve_ms_p50, 3) : "") << ","
          << (r.m.solve_ms_p99 ? fmt(*r.m.solve_ms_p99, 3) : "") << "," << fmt(r.m.hold_err_h_p95_m.value_or(NAN), 4) << ","
          << fmt(r.m.nav_err_h_p95_m.value_or(NAN), 4) << "," << fmt(r.m.thrust_tv_per_s.value_or(NAN), 2) << "," << r.csv << "\n";
    }
    file.commit();
  }

  // Markdown, one table per scenario and feedforward, with a verdict.
  std::ostringstream md;
  md << "# holdfast compare " << id << "\n\n";
  md << "Profile `" << (f.config_file.empty() ? f.profile : f.config_file)
     << "`. Settling: position error < 0.05 m and every angle error < 0.05 rad from then to the end of the run "
        "(architecture.md); under the realistic sensors and T200 thrusters the profile's wider realistic tolerance "
        "(sasuv6: 0.25 m, 0.1 rad), with the hold columns over t >= 20 s (docs/navigation.md). The paper does not define \"reaches DP\"; its claims are quoted beside ours. "
        "`xbound` is settle time over `min_time_bound_s` (per axis, no turning) and `xturn` over "
        "`lower_bound_turning_s` from `holdfast config check`.\n\n";
  if (!notes.empty()) md << "## What this configuration can do\n\n" << notes << "\n";
  std::string verdicts;
  for (const auto& suite : suites) {
  md << "# " << (suite == "ideal" ? "The paper's table: the true state, thrust as commanded (sensors and thrusters ideal)"
                                  : "Under the realistic sensors and T200 thrusters (the navigation filter's estimate)")
     << "\n\n";
  for (const auto& sc : f.scenarios) {
    for (const auto& ff : f.feedforwards) {
      md << "## " << suite << ": " << sc << ", feedforward `" << ff << "`\n\n";
      md << "| controller | settle [s] | paper's claim | xbound | xturn | final pos [m] | final att [rad] | IAE | "
            "thrust impulse [N s] | max abs u [N] | fallbacks | deadline misses | solve p50/p99 [ms] | hold p95 [m] | "
            "nav p95 [m] | thrust variation [N/s] |\n";
      md << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
      const Row* best = nullptr;
      const Row* lb = nullptr;
      const Row* pid = nullptr;
      for (const auto& r : rows) {
        if (r.suite != suite || r.scenario != sc || r.feedforward != ff) continue;
        const double st = r.m.settle_time_s.value_or(NAN);
        md << "| " << r.controller << " | " << fmtOpt(r.m.settle_time_s) << " | " << paperClaim(r) << " | "
           << fmt(st / r.bound_no_turn) << " | " << fmt(st / r.bound_turning) << " | " << fmt(r.m.final_pos_err_m, 4)
           << " | " << fmt(r.m.final_att_err_rad, 4) << " | " << fmt(r.m.iae) << " | " << fmt(r.m.thrust_impulse_ns, 1)
           << " | " << fmt(r.m.max_abs_u, 3) << " | " << r.m.fallback_count << " | " << r.m.deadline_misses << " | "
           << (r.m.solve_ms_p50 ? fmt(*r.m.solve_ms_p50, 3) + " / " + fmt(*r.m.solve_ms_p99, 3) : "-") << " | "
           << fmt(r.m.hold_err_h_p95_m.value_or(NAN), 3) << " | " << fmt(r.m.nav_err_h_p95_m.value_or(NAN), 3) << " | "
           << fmt(r.m.thrust_tv_per_s.value_or(NAN), 1) << " |\n";
        if (r.m.settle_time_s && (!best || !best->m.settle_time_s || *r.m.settle_time_s < *best->m.settle_time_s)) best = &r;
        if (r.controller == "lbmpc") lb = &r;
        if (r.controller == "pid") pid = &r;
      }
      md << "\n";
      std::ostringstream v;
      v << "- " << suite << ", " << sc << ", `" << ff << "`: ";
      if (best == nullptr) {
        v << "no controller settled.";
      } else {
        v << "fastest to settle: **" << best->controller << "** (" << fmt(*best->m.settle_time_s) << " s). ";
        if (lb != nullptr) {
          if (best->controller == "lbmpc") {
            v << "The paper's claim that LBMPC is fastest holds here. ";
          } else {
            v << "The paper's claim that LBMPC is fastest does **not** reproduce here (LBMPC: "
              << fmtOpt(lb->m.settle_time_s) << " s). ";
          }
          if (lb->paper_lbmpc > 0 && lb->m.settle_time_s) {
            v << "LBMPC " << (*lb->m.settle_time_s <= lb->paper_lbmpc ? "settles within" : "misses")
              << " the paper's " << fmt(lb->paper_lbmpc, 0) << " s. ";
          }
          if (pid != nullptr) {
            v << "LBMPC IAE " << fmt(lb->m.iae) << " vs PID alone " << fmt(pid->m.iae)
              << (lb->m.iae <= pid->m.iae ? " (no worse)." : " (**worse** than the secondary law alone).");
          }
        }
      }
      verdicts += v.str() + "\n";
      md << v.str() << "\n\n";
    }
  }
  }
  md << "## Verdicts\n\n" << verdicts << "\n";
  md << "Per-run CSVs are in `runs/`; plots `<suite>-<scenario>-<feedforward>.png` show trajectories (3D and top view), "
        "pose, velocities and thrusts per controller.\n";
  writeText(dir + "/compare.md", md.str());

  if (!f.no_plot) {
    const std::string cmd = "'" + pythonInterpreter() + "' '" + sourcePath("tools/plot_compare.py") + "' '" + dir +
                            "/compare.csv' '" + dir + "'";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "holdfast compare: the plots failed (tools/plot_compare.py)\n");
  }
  std::cout << md.str();
  std::fprintf(stderr, "holdfast compare: wrote %s (compare.md, compare.csv%s)\n", dir.c_str(),
               f.no_plot ? "" : ", <suite>-<scenario>-<feedforward>.png");
  return 0;
}

}  // namespace

void addCompareCommand(CLI::App& root, std::vector<Command>& out) {
  auto f = std::make_shared<CompareFlags>();
  CLI::App* c = root.add_subcommand(
      "compare", "The paper's three experiments for PD, PID, MPC, LMPC and LBMPC, with feedforward none (the "
                 "paper's) and observer; writes runs/compare-<id>/ (compare.md, compare.csv, plots).");
  c->add_option("--config", f->config_file, "Configuration file (default: the --profile)");
  c->add_option("--profile", f->profile, "Profile under deploy/config/")->capture_default_str();
  c->add_option("--scenarios", f->scenarios, "Scenarios to run")->delimiter(',')->capture_default_str();
  c->add_option("--controllers", f->controllers, "Controllers to run")->delimiter(',')->capture_default_str();
  c->add_option("--feedforwards", f->feedforwards, "Feedforward settings")->delimiter(',')->capture_default_str();
  c->add_option("--suites", f->suites, "ideal (the paper's table) and/or realistic (sensors and T200 thrusters)")
      ->delimiter(',')->capture_default_str();
  c->add_option_function<double>("--duration", [f](const double& v) { f->duration_s = v; },
                                 "Simulated seconds per run (default: the scenario's)");
  c->add_flag("--no-plot", f->no_plot, "Skip the PNG plots");
  out.push_back({c, [f] { return runCompare(*f); }});
}

}  // namespace holdfast::cli
