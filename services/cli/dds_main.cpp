// holdfast-cli-dds: every subcommand of holdfast-cli, the ones that need a
// DDS participant included (services/cli/dds_cli.h); holdfast-cli hands it
// the command lines it does not run itself. Exit status as holdfast-cli's.
#include <iostream>

#include "services/cli/app.h"

int main(int argc, char** argv) {
  CLI::App app{holdfast::cli::kCliDescription};
  std::vector<holdfast::cli::Command> commands;
  holdfast::cli::buildCommandLine(app, commands);
  const int rc = holdfast::cli::parseCommandLine(app, argc, argv, std::cout, std::cerr);
  if (rc >= 0) return rc;
  return holdfast::cli::runParsed(app, commands);
}
