// Runs a shell command and captures its output and exit status (for tests
// that go through the real binaries).
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace holdfast::testing {

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout (and stderr unless asked not to)
};

// With merge_stderr false, stderr goes to the test's own stderr.
inline CommandResult runCommand(const std::string& command, bool merge_stderr = true) {
  CommandResult r;
  FILE* p = ::popen((merge_stderr ? command + " 2>&1" : command).c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

inline std::string binary(const std::string& name) { return std::string(HOLDFAST_BIN_DIR) + "/" + name; }
inline std::string sourcePath(const std::string& rel) { return std::string(HOLDFAST_SOURCE_DIR) + "/" + rel; }

}  // namespace holdfast::testing
