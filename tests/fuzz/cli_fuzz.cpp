// The command line of every subcommand of holdfast-cli (sim, sil, compare,
// config, log, replay, setpoint and the operator commands, shm), parsed as
// main() parses it, strict numbers included; nothing is run. The input is
// the arguments separated by NUL bytes.
#include <sstream>
#include <string>
#include <vector>

#include "services/cli/app.h"
#include "tests/fuzz/target.h"

HOLDFAST_FUZZ_TARGET(cli) {
  std::vector<std::string> words{"holdfast"};
  std::string word;
  for (size_t i = 0; i < size && words.size() < 64; ++i) {
    if (data[i] == 0) {
      words.push_back(word);
      word.clear();
    } else {
      word += static_cast<char>(data[i]);
    }
  }
  if (!word.empty()) words.push_back(word);
  std::vector<const char*> argv;
  for (const auto& w : words) argv.push_back(w.c_str());
  CLI::App app{"fuzz"};
  std::vector<holdfast::cli::Command> commands;
  holdfast::cli::buildCommandLine(app, commands);
  std::ostringstream out, err;
  const int rc = holdfast::cli::parseCommandLine(app, static_cast<int>(argv.size()), argv.data(), out, err);
  // A refusal must say something; a parse that succeeded picked one command.
  if (rc == 2 && err.str().empty()) __builtin_trap();
  return 0;
}
