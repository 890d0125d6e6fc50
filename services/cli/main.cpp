// holdfast-cli: the in-process subcommands of tools/holdfast. Exit status:
// 0 success, 1 the command ran and found a problem, 2 bad input (flag or file).
#include <cstdio>
#include <exception>
#include <string>

#include "common/util/output_file.h"
#include "services/cli/commands.h"
#include "services/common/service.h"

namespace {

// CLI11 2.1 answers an unknown word where a subcommand is required with "A
// subcommand is required", naming neither the word nor the choices (issue
// #16). Walks argv down the subcommand tree and names both.
std::string unknownSubcommand(CLI::App& root, int argc, char** argv) {
  CLI::App* app = &root;
  std::string path = "holdfast";
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.empty() || word[0] == '-') return "";  // a flag: CLI11's own messages apply from here
    const auto subs = app->get_subcommands([](CLI::App*) { return true; });
    if (subs.empty()) return "";
    CLI::App* next = nullptr;
    std::string names;
    for (CLI::App* s : subs) {
      if (s->check_name(word)) next = s;
      names += (names.empty() ? "" : ", ") + s->get_name();
    }
    if (next == nullptr) {
      return path + ": unknown subcommand '" + (word.size() > 64 ? word.substr(0, 64) + "..." : word) + "' (the subcommands: " +
             names + ")";
    }
    app = next;
    path += " " + next->get_name();
  }
  return "";
}

}  // namespace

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
  holdfast::service::strictNumbers(&app);
  if (const std::string why = unknownSubcommand(app, argc, argv); !why.empty()) {
    std::fprintf(stderr, "%s\n", why.c_str());
    return 2;
  }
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
  std::string name = "holdfast";
  try {
    for (auto& c : commands) {
      if (!c.app->parsed()) continue;
      std::string words;
      for (const CLI::App* a = c.app; a != nullptr && a != &app; a = a->get_parent()) {
        words = a->get_name() + (words.empty() ? "" : " " + words);
      }
      name = "holdfast " + words;
      return c.run();
    }
  } catch (const holdfast::WriteError& e) {
    // An output that could not be written whole (issue #16): the command failed.
    std::fprintf(stderr, "%s: %s\n", name.c_str(), e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "holdfast: %s\n", e.what());
    return 2;
  }
  std::fprintf(stderr, "holdfast: no command given (try --help)\n");
  return 2;
}
