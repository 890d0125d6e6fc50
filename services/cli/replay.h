// `holdfast replay`: its flags, and its one mode that needs Fast DDS.
//
// --into-controller and --into-navigator run in holdfast-cli, which does not
// link Fast DDS (issue #14: half of the process start); --publish runs in
// holdfast-cli-dds, which registers `publishLog` (services/cli/dds_cli.h).
#pragma once

#include <string>
#include <vector>

#include "services/cli/commands.h"

namespace holdfast::cli {

struct LogData;

struct ReplayFlags {
  std::string log;
  bool into_controller = false;
  bool into_navigator = false;
  bool publish = false;
  std::string config_file;
  double tolerance = 1e-9;
  bool plot = false;
  bool json = false;
  double rate = 1.0;
  int jobs = 0;
  int domain = -1;
  std::string dds_profile;
  std::string secure_dir;
  std::string identity = "holdfast-replay";
};

// Re-publishes the recorded inputs of the controller on DDS (--publish).
using ReplayPublisher = int (*)(const ReplayFlags&, const LogData&);
int publishLog(const ReplayFlags& f, const LogData& d);  // services/cli/replay_publish.cpp

// `replay`. Without a publisher (holdfast-cli), --publish hands the whole
// command line to holdfast-cli-dds before the log is read.
void addReplayCommand(CLI::App& root, std::vector<Command>& out, ReplayPublisher publisher);

}  // namespace holdfast::cli
