// The command line of holdfast-cli: the subcommand tree and its parsing,
// apart from running a command, so that the fuzzer (tests/fuzz) parses
// exactly what users type.
#pragma once

#include <ostream>
#include <vector>

#include "services/cli/commands.h"

namespace holdfast::cli {

inline constexpr const char* kCliDescription =
    "Holdfast: dynamic positioning with LBMPC (use it through tools/holdfast)";

// Every subcommand, with strict numbers on every numeric flag: holdfast-cli-dds
// (services/cli/command_line.cpp).
void buildCommandLine(CLI::App& app, std::vector<Command>& commands);

// The subcommands that need no DDS participant, the same way: holdfast-cli
// (services/cli/dds_cli.h). `replay --publish` hands over to holdfast-cli-dds.
void buildOfflineCommandLine(CLI::App& app, std::vector<Command>& commands);

// Whether argv[1] is a subcommand of `app` (else holdfast-cli hands the
// command line over: --help, an unknown word, a DDS subcommand).
bool namesSubcommand(CLI::App& app, int argc, const char* const* argv);

// Parses argv. Returns -1 when a command is to run (see runParsed), else the
// exit status (0 after --help, 2 for a bad command line, the message in err).
int parseCommandLine(CLI::App& app, int argc, const char* const* argv, std::ostream& out, std::ostream& err);

// Runs the parsed command; a WriteError exits 1 naming the file, any other
// error 2.
int runParsed(CLI::App& app, std::vector<Command>& commands);

}  // namespace holdfast::cli
