// The whole command line of holdfast-cli-dds, the DDS subcommands included
// (services/cli/dds_cli.h). Apart from app.cpp so that holdfast-cli, which
// builds only the offline part, does not pull the DDS commands in.
#include "services/cli/app.h"
#include "services/cli/replay.h"
#include "services/common/strict_numbers.h"

namespace holdfast::cli {

void buildCommandLine(CLI::App& app, std::vector<Command>& commands) {
  app.name("holdfast");
  app.require_subcommand(1);
  addConfigCommands(app, commands);
  addSimCommand(app, commands);
  addCompareCommand(app, commands);
  addSilCommand(app, commands);
  addLogCommands(app, commands);
  addReplayCommand(app, commands, publishLog);
  addOperatorCommands(app, commands);
  addShmCommands(app, commands);
  service::strictNumbers(&app);
}

}  // namespace holdfast::cli
