// Subcommands of holdfast-cli. Each add* function registers its CLI11
// subcommands and the function to run when one of them was given.
#pragma once

#include <functional>
#include <vector>

#include <CLI/CLI.hpp>

namespace holdfast::cli {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

void addConfigCommands(CLI::App& root, std::vector<Command>& out);
void addSimCommand(CLI::App& root, std::vector<Command>& out);
void addCompareCommand(CLI::App& root, std::vector<Command>& out);
void addSilCommand(CLI::App& root, std::vector<Command>& out);
void addLogCommands(CLI::App& root, std::vector<Command>& out);
// addReplayCommand: services/cli/replay.h
void addOperatorCommands(CLI::App& root, std::vector<Command>& out);  // setpoint, monitor
void addShmCommands(CLI::App& root, std::vector<Command>& out);       // shm status, shm clean

}  // namespace holdfast::cli
