#include "services/cli/app.h"

#include <cstdio>
#include <exception>
#include <sstream>
#include <string>

#include "common/util/format.h"
#include "common/util/output_file.h"
#include "services/cli/replay.h"
#include "services/common/strict_numbers.h"

namespace holdfast::cli {

namespace {

// CLI11 2.1 answers an unknown word where a subcommand is required with "A
// subcommand is required", naming neither the word nor the choices (issue
// #16). Walks argv down the subcommand tree and names both.
std::string unknownSubcommand(CLI::App& root, int argc, const char* const* argv) {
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
      return path + ": unknown subcommand '" + printable(word, 64) + "' (the subcommands: " +
             names + ")";
    }
    app = next;
    path += " " + next->get_name();
  }
  return "";
}

}  // namespace

void buildOfflineCommandLine(CLI::App& app, std::vector<Command>& commands) {
  app.name("holdfast");
  app.require_subcommand(1);
  addConfigCommands(app, commands);
  addSimCommand(app, commands);
  addCompareCommand(app, commands);
  addLogCommands(app, commands);
  addReplayCommand(app, commands, nullptr);
  service::strictNumbers(&app);
}

bool namesSubcommand(CLI::App& app, int argc, const char* const* argv) {
  if (argc < 2) return false;
  const std::string word = argv[1];
  for (CLI::App* s : app.get_subcommands([](CLI::App*) { return true; })) {
    if (s->check_name(word)) return true;
  }
  return false;
}

int parseCommandLine(CLI::App& app, int argc, const char* const* argv, std::ostream& out, std::ostream& err) {
  if (const std::string why = unknownSubcommand(app, argc, argv); !why.empty()) {
    err << why << "\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e, out, err);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e, out, err);
  } catch (const CLI::ParseError& e) {
    // CLI11 echoes what it was given whole: raw bytes and 5,000-character
    // values reach the terminal as they are (issue #16).
    std::ostringstream text;
    app.exit(e, out, text);
    std::istringstream lines(text.str());
    for (std::string line; std::getline(lines, line);) err << printable(line, 300) << "\n";
    return 2;
  }
  return -1;
}

int runParsed(CLI::App& app, std::vector<Command>& commands) {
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

}  // namespace holdfast::cli
