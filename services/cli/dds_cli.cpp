#include "services/cli/dds_cli.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "common/util/install_layout.h"

namespace holdfast::cli {

namespace {
int g_argc = 0;
char** g_argv = nullptr;
}  // namespace

void keepCommandLine(int argc, char** argv) {
  g_argc = argc;
  g_argv = argv;
}

int runInDdsCli() {
  const std::string path = util::executableDirectory() + "/" + kDdsCliName;
  std::vector<char*> args;
  args.push_back(const_cast<char*>(path.c_str()));
  for (int i = 1; i < g_argc; ++i) args.push_back(g_argv[i]);
  args.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  ::execv(path.c_str(), args.data());
  const int err = errno;
  std::fprintf(stderr, "holdfast: this command runs in %s, which could not be started: %s: %s\n", kDdsCliName,
               path.c_str(), std::strerror(err));
  return 2;
}

}  // namespace holdfast::cli
