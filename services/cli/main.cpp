// holdfast-cli: the in-process subcommands of tools/holdfast. Exit status:
// 0 success, 1 the command ran and found a problem, 2 bad input (flag or file).
//
// It runs the subcommands that need no DDS participant and links no Fast DDS;
// every other command line runs in holdfast-cli-dds (services/cli/dds_cli.h).
#include <iostream>

#include "services/cli/app.h"
#include "services/cli/dds_cli.h"

int main(int argc, char** argv) {
  holdfast::cli::keepCommandLine(argc, argv);
  CLI::App app{holdfast::cli::kCliDescription};
  std::vector<holdfast::cli::Command> commands;
  holdfast::cli::buildOfflineCommandLine(app, commands);
  if (!holdfast::cli::namesSubcommand(app, argc, argv)) return holdfast::cli::runInDdsCli();
  const int rc = holdfast::cli::parseCommandLine(app, argc, argv, std::cout, std::cerr);
  if (rc >= 0) return rc;
  return holdfast::cli::runParsed(app, commands);
}
