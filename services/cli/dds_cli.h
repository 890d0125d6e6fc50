// holdfast-cli and holdfast-cli-dds (issue #14).
//
// holdfast-cli runs the subcommands that need no DDS participant (config,
// sim, compare, log, replay --into-controller and --into-navigator) and does
// not link Fast DDS: loading libfastrtps and what only it needs (OpenSSL,
// tinyxml2, foonathan_memory) was half of the 25 ms that `holdfast-cli config
// --help` took, and issue #14's 500x gives the replay of a 60 s log 120 ms
// in all.
//
// Every other command line (sil, setpoint, arm, disarm, estop, reset,
// monitor, shm, replay --publish, --help, an unknown word) it hands, whole,
// to holdfast-cli-dds beside it, with execv: the same process id, the same
// arguments and the exit status of the command. holdfast-cli-dds has every
// subcommand, so it can also be run directly.
#pragma once

namespace holdfast::cli {

inline constexpr const char* kDdsCliName = "holdfast-cli-dds";

// main() keeps argv for a later handoff (replay --publish is known only
// once the command line is parsed).
void keepCommandLine(int argc, char** argv);

// execv of holdfast-cli-dds (in the running executable's directory) with the
// kept command line; argv[0] becomes its path, so that `pgrep -f
// <bin>/holdfast` still finds the process. Returns only when the exec
// failed: 2, with the path and the reason on stderr.
int runInDdsCli();

}  // namespace holdfast::cli
