// A process a test starts and leaves running while it does other things:
// `sh -c 'exec COMMAND'` with stdout and stderr to files, stopped with
// SIGTERM (then SIGKILL) when the test is done with it or goes out of scope.
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

#include "tests/support/sil_run.h"

namespace holdfast::testing {

class Background {
 public:
  Background(const std::string& command, const std::string& out_file, const std::string& err_file)
      : out_(out_file), err_(err_file) {
    const std::string sh = "exec " + command + " >" + out_file + " 2>" + err_file;
    pid_ = fork();
    if (pid_ == 0) {
      execl("/bin/sh", "sh", "-c", sh.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
  }
  ~Background() { stop(); }
  Background(const Background&) = delete;
  Background& operator=(const Background&) = delete;

  // Waits until its stdout holds `needle`; false after timeout_s or if it exited.
  bool waitForOutput(const std::string& needle, double timeout_s) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < until) {
      if (stdoutText().find(needle) != std::string::npos) return true;
      if (exited()) return stdoutText().find(needle) != std::string::npos;
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
    }
    return false;
  }
  // SIGTERM, up to 10 s, then SIGKILL; the exit status (128 + signal if killed).
  int stop() {
    if (pid_ <= 0 || done_) return status_;
    ::kill(pid_, SIGTERM);
    for (int i = 0; i < 400 && !exited(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(25));
    if (!done_) {
      ::kill(pid_, SIGKILL);
      int st = 0;
      waitpid(pid_, &st, 0);
      record(st);
    }
    return status_;
  }
  // Waits for it to exit by itself (up to timeout_s, then stop()).
  int wait(double timeout_s) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (!exited() && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(25));
    return done_ ? status_ : stop();
  }
  bool exited() {
    if (done_) return true;
    int st = 0;
    if (waitpid(pid_, &st, WNOHANG) == pid_) record(st);
    return done_;
  }
  std::string stdoutText() const { return readText(out_); }
  std::string stderrText() const { return readText(err_); }
  pid_t pid() const { return pid_; }

 private:
  void record(int st) {
    done_ = true;
    status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  }
  std::string out_, err_;
  pid_t pid_ = -1;
  bool done_ = false;
  int status_ = -1;
};

}  // namespace holdfast::testing
