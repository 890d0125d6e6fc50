// Child processes of `holdfast sil`: started with fork/exec as its own
// children (not daemonised), with PR_SET_PDEATHSIG so that they exit if the
// supervisor is killed. Their stdout carries the READY / STATS protocol of
// services/common/service.h; their stderr goes to a log file.
#pragma once

#include <sched.h>

#include <sys/types.h>

#include <chrono>
#include <map>
#include <string>
#include <deque>
#include <vector>

namespace holdfast::cli {

struct Child {
  std::string name;                 // holdfast-plant, ...
  std::vector<std::string> argv;    // argv[0] is the binary's path
  std::string log_file;
  pid_t pid = -1;
  int stdout_fd = -1;
  std::string pending;              // partial stdout line
  bool ready = false;
  bool running = false;
  bool expected_exit = false;       // we asked it to stop
  int exit_code = -1;               // when it exited normally
  int signal = 0;                   // when a signal ended it
  int restarts = 0;
  double cpu_s = 0.0;               // user + system CPU time of its runs (wait4)
  std::string stats;                // the JSON of its STATS line
  bool stop_last = false;           // stopAll stops it after the others have exited (the logger)
};

class Supervisor {
 public:
  ~Supervisor();
  // Starts the child; throws std::runtime_error when fork/exec fails.
  void start(Child* c);
  // Reads stdout of every running child, reaps exited ones; waits up to
  // `timeout` for something to happen.
  void poll(std::chrono::milliseconds timeout);
  std::deque<Child>& children() { return children_; }
  Child* find(const std::string& name);
  Child& add(Child c);
  // SIGTERM, then SIGKILL after `grace`; reaps. The children marked
  // stop_last (the logger) only after every other one has exited: a writer
  // flushes its last samples to its readers as it exits (common/transport,
  // Writer's destructor), and the logger must still be there to take them.
  void stopAll(std::chrono::milliseconds grace);
  void signal(const std::string& name, int sig);
  bool allReady() const;
  // A child that exited without being asked to.
  std::vector<const Child*> died() const;

 private:
  // The CPUs the supervisor could use when it was made: a child gets them
  // back before exec, so that pinning the supervisor afterwards (sil --pin)
  // does not pin a service it restarts.
  cpu_set_t spawn_cpus_ = initialCpus();
  static cpu_set_t initialCpus();
  void reap();
  void readLines(Child* c);
  std::deque<Child> children_;  // stable references
};

}  // namespace holdfast::cli
