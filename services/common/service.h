// What every Holdfast service main() shares: the common flags, the
// configuration, the DDS participant, signals, readiness and the statistics
// line the supervisor (`holdfast sil`) reads.
//
// Protocol on stdout (one line each, the rest of the output goes to stderr):
//   READY <service>            all endpoints matched their peers
//   STATS <service> <json>     counters at exit
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/config/loader.h"
#include "common/transport/transport.h"
#include "services/common/strict_numbers.h"

namespace holdfast::service {

using Clock = std::chrono::steady_clock;

// The DDS flags of every service and operator tool: --domain, --dds-profile,
// --secure, --identity, --peer, --interface.
struct DdsOptions {
  int domain = 0;
  std::string dds_profile;              // default: deploy/dds/sil.xml
  std::string secure_dir;
  std::string identity;                 // DDS Security identity and participant name (default: the program's)
  std::vector<std::string> peers;       // split deployment: initial peers (else HOLDFAST_DDS_PEERS)
  std::vector<std::string> interfaces;  // ...and interface allow-list (else HOLDFAST_DDS_INTERFACES)
};

void addDdsOptions(CLI::App* app, DdsOptions* o);
// The participant these flags describe; `name` unless --identity is given.
transport::ParticipantOptions participantOptions(const std::string& name, const DdsOptions& o);

struct CommonOptions : DdsOptions {
  std::string config_file;
  bool realtime = false;
  std::string run_id;
  double ready_timeout_s = 30.0;
  int rt_priority = 0;       // > 0: SCHED_FIFO at this priority for every thread (needs CAP_SYS_NICE)
  int cpu = -1;              // >= 0: every thread on this CPU (sched_setaffinity); issue #14
};

// Applies --rt-priority and --cpu to the calling thread, which every thread
// created after it inherits: call it before any thread exists (the DDS
// threads, the solver's worker). Warns (and carries on) without permission
// for SCHED_FIFO; a --cpu this process may not use exits 2, naming it.
// makeParticipant calls it; the controller calls it earlier, before its
// solver's worker starts (a worker started first ran SCHED_OTHER under
// --rt-priority: found in issue #14).
void applySchedulingOrWarn(const std::string& service, const CommonOptions& o);

// The CPUs the calling thread may run on (sched_getaffinity), ascending.
std::vector<int> allowedCpus();

void addCommonOptions(CLI::App* app, CommonOptions* o);

// Parses argv (numbers strictly, strictNumbers); on a bad flag prints
// CLI11's message and exits 2; --help exits 0.
void parseOrExit(CLI::App& app, int argc, char** argv);

// Loads and validates the config named by --config; on error prints the
// message (file, line, field, value) and exits 2.
config::LoadedConfig loadConfigOrExit(const std::string& service, const std::string& file);

// SIGINT / SIGTERM set the stop flag; SIGUSR1 sets the start flag.
void installSignalHandlers();
bool stopRequested();
bool startRequested();

std::unique_ptr<transport::Participant> makeParticipant(const std::string& service, const CommonOptions& o);

// QoS profile names for the control topics in this mode.
std::string controlProfile(const CommonOptions& o);
std::string loggerProfile(const CommonOptions& o);
// The controller's and allocator's status: reliable in both modes; in real
// time with the relaxed liveliness of deploy/dds/qos.xml (issue #13).
std::string statusProfile(const CommonOptions& o);
// The logger's readers of those statuses: "logger" in lockstep,
// "logger_status_realtime" in real time (qos.xml says why they differ).
std::string loggerStatusProfile(const CommonOptions& o);

void announceReady(const std::string& service);
// `json`: the service's counters, an object; "written_by_topic" is added to it, the
// samples `participant` wrote by topic (Participant::writtenByTopic), which
// `holdfast sil` sets against the logger's counts (a sample that never
// reached the logger is one its readers cannot count).
void announceStats(const std::string& service, const std::string& json, const transport::Participant& participant);

// Waits (notifier-driven, with a timeout) until `ready()` is true; false on
// stop or timeout.
template <typename F>
bool waitFor(transport::Notifier& n, double timeout_s, F ready) {
  const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  while (!ready()) {
    if (stopRequested() || Clock::now() > end) return false;
    n.waitUntil(std::min(end, Clock::now() + std::chrono::milliseconds(50)));
  }
  return true;
}

// Lockstep: a topside copy (the "link" and "telemetry" writer profiles, best
// effort and volatile) is written from the first step on, so a reader that
// matches late misses its first samples, and the log's count of them would
// depend on discovery. Gives each writer's reader (the logger, in sil; at sea
// holdfast-link, or nobody) up to 0.5 s to match before the service announces
// ready. Real time: no wait (samples come and go there).
template <typename... W>
void awaitTopsideReaders(transport::Notifier& n, const CommonOptions& o, const W&... writers) {
  if (o.realtime) return;
  waitFor(n, 0.5, [&] { return ((writers.matchedReaders() >= 1) && ...); });
}

std::string sourcePath(const std::string& rel);

// Runs a service body; a transport or config error ends it with a message
// and exit status 2 instead of an abort.
int guarded(const std::string& service, const std::function<int()>& body);

// Counters of a reader as a JSON object.
std::string countersJson(const transport::ReaderCounters& c);

}  // namespace holdfast::service
