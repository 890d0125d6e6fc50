// Strict numbers on the command line (issue #16), apart from service.cpp so
// that holdfast-cli, which links no Fast DDS (services/cli/dds_cli.h), can
// use them.
#pragma once

#include <CLI/CLI.hpp>

namespace holdfast::service {

// Every numeric option of `app` and its subcommands (CLI11 type INT, UINT or
// FLOAT) takes only a complete decimal number that fits its type: CLI11 2.1
// alone accepts "" as 0, clamps 99999999999999999999 to the largest value,
// reads 010 as octal and 0x10 as hex, and takes "nan" (issue #16). The
// error names the flag and the value.
void strictNumbers(CLI::App* app);

}  // namespace holdfast::service
