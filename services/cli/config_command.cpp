// holdfast config check [FILE] [--profile NAME] [--scenario NAME] [--json]
#include <cstdio>
#include <iostream>

#include "common/config/check.h"
#include "common/config/loader.h"
#include "services/cli/commands.h"

namespace holdfast::cli {

namespace {

struct CheckOptions {
  std::string file;
  std::string profile = "sasuv6";
  std::string scenario;
  bool json = false;
};

int runCheck(const CheckOptions& o) {
  const std::string path = o.file.empty() ? config::profilePath(o.profile) : o.file;
  config::LoadedConfig loaded;
  config::ConfigCheck report;
  try {
    loaded = config::loadConfig(path);
    report = config::checkConfig(loaded, o.scenario);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "holdfast config check: %s\n", e.what());
    return 2;
  }
  std::cout << (o.json ? config::toJson(report) + "\n" : config::toText(report));
  if (!report.problems.empty() && o.json) {
    for (const auto& p : report.problems) std::fprintf(stderr, "holdfast config check: %s\n", p.c_str());
  }
  return report.problems.empty() ? 0 : 1;
}

}  // namespace

void addConfigCommands(CLI::App& root, std::vector<Command>& out) {
  CLI::App* config = root.add_subcommand("config", "Configuration files: check what the paper states");
  config->require_subcommand(1);
  auto opts = std::make_shared<CheckOptions>();
  CLI::App* check = config->add_subcommand(
      "check",
      "Load a configuration and compute the paper's checks: rank of S (P-5), J+ and tau_max "
      "(26)-(28), Assumption 2, Theorem 1 (31), the region of attraction (40) and minimum-time "
      "bounds. Exit 0 usable, 1 cannot work as configured, 2 cannot be read.");
  check->add_option("file", opts->file, "Configuration file (default: the --profile)");
  check->add_option("--profile", opts->profile, "Profile name under deploy/config/")
      ->capture_default_str();
  check->add_option("--scenario", opts->scenario, "Scenario for the start-state figures (default: the config's)");
  check->add_flag("--json", opts->json, "One JSON object instead of text");
  out.push_back({check, [opts] { return runCheck(*opts); }});
}

}  // namespace holdfast::cli
