#include "services/cli/supervisor.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace holdfast::cli {

Supervisor::~Supervisor() { stopAll(std::chrono::milliseconds(2000)); }

cpu_set_t Supervisor::initialCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) {
    for (int c = 0; c < CPU_SETSIZE; ++c) CPU_SET(c, &set);
  }
  return set;
}

Child& Supervisor::add(Child c) {
  children_.push_back(std::move(c));
  return children_.back();
}

Child* Supervisor::find(const std::string& name) {
  for (auto& c : children_) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

void Supervisor::start(Child* c) {
  int out[2];
  if (pipe2(out, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  const int log = ::open(c->log_file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (log < 0) throw std::runtime_error("cannot open " + c->log_file + ": " + std::strerror(errno));
  std::vector<char*> args;
  for (auto& a : c->argv) args.push_back(a.data());
  args.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    // The child: die with the supervisor, stdout to the pipe, stderr to the log.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);
    sched_setaffinity(0, sizeof spawn_cpus_, &spawn_cpus_);
    dup2(out[1], STDOUT_FILENO);
    dup2(log, STDERR_FILENO);
    execv(args[0], args.data());
    std::fprintf(stderr, "cannot exec %s: %s\n", args[0], std::strerror(errno));
    _exit(127);
  }
  ::close(out[1]);
  ::close(log);
  fcntl(out[0], F_SETFL, fcntl(out[0], F_GETFL) | O_NONBLOCK);
  c->pid = pid;
  c->stdout_fd = out[0];
  c->running = true;
  c->ready = false;
  c->pending.clear();
}

void Supervisor::readLines(Child* c) {
  if (c->stdout_fd < 0) return;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(c->stdout_fd, buf, sizeof buf);
    if (n <= 0) break;
    c->pending.append(buf, static_cast<size_t>(n));
  }
  size_t nl;
  while ((nl = c->pending.find('\n')) != std::string::npos) {
    const std::string line = c->pending.substr(0, nl);
    c->pending.erase(0, nl + 1);
    if (line.rfind("READY ", 0) == 0) c->ready = true;
    if (line.rfind("STATS ", 0) == 0) {
      const size_t sp = line.find(' ', 6);
      if (sp != std::string::npos) c->stats = line.substr(sp + 1);
    }
  }
}

void Supervisor::reap() {
  for (auto& c : children_) {
    if (!c.running) continue;
    int status = 0;
    rusage ru{};
    const pid_t r = wait4(c.pid, &status, WNOHANG, &ru);
    if (r != c.pid) continue;
    c.cpu_s += static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
               static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) * 1e-6;
    readLines(&c);
    c.running = false;
    if (WIFEXITED(status)) c.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) c.signal = WTERMSIG(status);
    if (c.stdout_fd >= 0) ::close(c.stdout_fd);
    c.stdout_fd = -1;
  }
}

void Supervisor::poll(std::chrono::milliseconds timeout) {
  std::vector<pollfd> fds;
  for (auto& c : children_) {
    if (c.running && c.stdout_fd >= 0) fds.push_back({c.stdout_fd, POLLIN, 0});
  }
  ::poll(fds.data(), fds.size(), static_cast<int>(timeout.count()));
  for (auto& c : children_) readLines(&c);
  reap();
}

void Supervisor::signal(const std::string& name, int sig) {
  if (Child* c = find(name); c != nullptr && c->running) ::kill(c->pid, sig);
}

void Supervisor::stopAll(std::chrono::milliseconds grace) {
  for (const bool last : {false, true}) {
    const auto stopping = [&](const Child& c) { return c.running && c.stop_last == last; };
    for (auto& c : children_) {
      if (stopping(c)) {
        c.expected_exit = true;
        ::kill(c.pid, SIGTERM);
        ::kill(c.pid, SIGCONT);  // a stopped child cannot act on SIGTERM
      }
    }
    const auto any = [&] { return std::any_of(children_.begin(), children_.end(), stopping); };
    const auto end = std::chrono::steady_clock::now() + grace;
    while (any() && std::chrono::steady_clock::now() < end) poll(std::chrono::milliseconds(20));
    for (auto& c : children_) {
      if (stopping(c)) ::kill(c.pid, SIGKILL);
    }
    while (any()) poll(std::chrono::milliseconds(20));
  }
}

bool Supervisor::allReady() const {
  for (const auto& c : children_) {
    if (!c.ready) return false;
  }
  return true;
}

std::vector<const Child*> Supervisor::died() const {
  std::vector<const Child*> out;
  for (const auto& c : children_) {
    if (!c.running && !c.expected_exit && (c.signal != 0 || c.exit_code != 0)) out.push_back(&c);
  }
  return out;
}

}  // namespace holdfast::cli
