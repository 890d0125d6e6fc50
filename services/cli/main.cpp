// holdfast-cli: the in-process subcommands of tools/holdfast. Exit status:
// 0 success, 1 the command ran and found a problem, 2 bad input (flag or file).
#include <cstdio>
#include <exception>

#include "services/cli/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"Holdfast: dynamic positioning with LBMPC (use it through tools/holdfast)"};
  app.name("holdfast");
  app.require_subcommand(1);
  std::vector<holdfast::cli::Command> commands;
  holdfast::cli::addConfigCommands(app, commands);
  holdfast::cli::addSimCommand(app, commands);
  holdfast::cli::addCompareCommand(app, commands);
  holdfast::cli::addSilCommand(app, commands);
  holdfast::cli::addLogCommands(app, commands);
  holdfast::cli::addReplayCommand(app, commands);
  holdfast::cli::addOperatorCommands(app, commands);
  holdfast::cli::addShmCommands(app, commands);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  try {
    for (auto& c : commands) {
      if (c.app->parsed()) return c.run();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "holdfast: %s\n", e.what());
    return 2;
  }
  std::fprintf(stderr, "holdfast: no command given (try --help)\n");
  return 2;
}
