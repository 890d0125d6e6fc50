// holdfast-cli: the in-process subcommands of tools/holdfast. Exit status:
// 0 success, 1 the command ran and found a problem, 2 bad input (flag or file).
#include <iostream>

#include "services/cli/app.h"

int main(int argc, char** argv) {
  CLI::App app{"Holdfast: dynamic positioning with LBMPC (use it through tools/holdfast)"};
  std::vector<holdfast::cli::Command> commands;
  holdfast::cli::buildCommandLine(app, commands);
  const int rc = holdfast::cli::parseCommandLine(app, argc, argv, std::cout, std::cerr);
  if (rc >= 0) return rc;
  return holdfast::cli::runParsed(app, commands);
}
