#include "services/common/service.h"

#include <sched.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <iostream>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "common/transport/domain.h"
#include "common/util/install_layout.h"
#include "common/util/json.h"

namespace holdfast::service {

namespace {
std::atomic<bool> g_stop{false};
std::atomic<bool> g_start{false};

extern "C" void onStop(int) { g_stop = true; }
extern "C" void onStart(int) { g_start = true; }
}  // namespace

int guarded(const std::string& service, const std::function<int()>& body) {
  int rc = 2;
  try {
    rc = body();
  } catch (const transport::TransportError& e) {
    std::fprintf(stderr, "%s: %s\n", service.c_str(), e.what());
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "%s: %s\n", service.c_str(), e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", service.c_str(), e.what());
    rc = 1;
  }
  if (transport::writersAbandoned()) {
    // Fast DDS's own teardown at exit would hang on the writers left
    // undeleted (common/transport, Writer's destructor), on a return or
    // after an exception alike: end here.
    spdlog::default_logger()->flush();
    std::cout.flush();
    std::fflush(stdout);
    std::fflush(stderr);
    std::_Exit(rc);
  }
  return rc;
}

std::string sourcePath(const std::string& rel) { return util::dataPath(rel); }

void addDdsOptions(CLI::App* app, DdsOptions* o) {
  app->add_option("--domain", o->domain, "DDS domain id (0..232)")->check(CLI::Range(0, 232))->capture_default_str();
  app->add_option("--dds-profile", o->dds_profile,
                  "Fast DDS participant profile (default deploy/dds/sil.xml; split: deploy/dds/vehicle.xml, topside.xml)");
  app->add_option("--secure", o->secure_dir, "DDS Security directory written by deploy/security/make-pki");
  app->add_option("--identity", o->identity, "DDS participant name and security identity");
  app->add_option("--peer", o->peers, "DDS initial peer, IPv4 (repeatable; default $HOLDFAST_DDS_PEERS)")
      ->delimiter(',');
  app->add_option("--interface", o->interfaces,
                  "Only use this IPv4 interface address for DDS over UDP (repeatable; default $HOLDFAST_DDS_INTERFACES)")
      ->delimiter(',');
}

transport::ParticipantOptions participantOptions(const std::string& name, const DdsOptions& o) {
  transport::ParticipantOptions p;
  p.domain = o.domain;
  p.name = o.identity.empty() ? name : o.identity;
  p.profiles_file = o.dds_profile.empty() ? sourcePath("deploy/dds/sil.xml") : o.dds_profile;
  p.security_dir = o.secure_dir;
  p.peers = o.peers;
  p.interfaces = o.interfaces;
  return p;
}

void addCommonOptions(CLI::App* app, CommonOptions* o) {
  app->add_option("--config", o->config_file, "Configuration file (every process reads the same one)")->required();
  addDdsOptions(app, o);
  app->add_flag("--realtime", o->realtime, "Real-time mode: best-effort control topics, wall-clock stepping");
  app->add_option("--run-id", o->run_id, "Run id (for logs)");
  app->add_option("--rt-priority", o->rt_priority, "SCHED_FIFO priority for all threads (0: normal scheduling)")
      ->check(CLI::Range(0, 99));
  app->add_option("--cpu", o->cpu,
                  "Run every thread of this service on this CPU (-1: wherever the kernel puts them). `holdfast sil` "
                  "spreads the services over the CPUs it may use")
      ->check(CLI::Range(-1, CPU_SETSIZE - 1));
  app->add_option("--ready-timeout", o->ready_timeout_s, "Seconds to wait for peers before giving up")
      ->capture_default_str();
}

void parseOrExit(CLI::App& app, int argc, char** argv) {
  strictNumbers(&app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    std::exit(app.exit(e));
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    std::exit(2);
  }
}

config::LoadedConfig loadConfigOrExit(const std::string& service, const std::string& file) {
  try {
    return config::loadConfig(file);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "%s: %s\n", service.c_str(), e.what());
    std::exit(2);
  }
}

void installSignalHandlers() {
  struct sigaction sa {};
  sa.sa_handler = onStop;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  struct sigaction su {};
  su.sa_handler = onStart;
  sigemptyset(&su.sa_mask);
  sigaction(SIGUSR1, &su, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
  // spdlog writes to stdout by default, which is sil's READY/STATS pipe: a
  // service's errors ("peers not matched ...") never reached its log file.
  spdlog::set_default_logger(spdlog::stderr_color_mt("holdfast"));
}

bool stopRequested() { return g_stop.load(); }
bool startRequested() { return g_start.load(); }

std::vector<int> allowedCpus() {
  std::vector<int> out;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return out;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &set)) out.push_back(c);
  }
  return out;
}

void applySchedulingOrWarn(const std::string& service, const CommonOptions& o) {
  static bool applied = false;  // once per process (the controller calls it early)
  if (applied) return;
  applied = true;
  if (o.cpu >= 0) {
    const std::vector<int> allowed = allowedCpus();
    if (std::find(allowed.begin(), allowed.end(), o.cpu) == allowed.end()) {
      std::string list;
      for (int c : allowed) list += (list.empty() ? "" : ",") + std::to_string(c);
      std::fprintf(stderr, "%s: --cpu %d: not a CPU this process may run on (allowed: %s)\n", service.c_str(), o.cpu,
                   list.c_str());
      std::exit(2);
    }
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(o.cpu, &one);
    if (sched_setaffinity(0, sizeof one, &one) != 0) {
      std::fprintf(stderr, "%s: --cpu %d: %s\n", service.c_str(), o.cpu, std::strerror(errno));
      std::exit(2);
    }
  }
  if (o.rt_priority <= 0) return;
  sched_param p{};
  p.sched_priority = o.rt_priority;
  if (sched_setscheduler(0, SCHED_FIFO, &p) != 0) {
    std::fprintf(stderr, "%s: warning: cannot use SCHED_FIFO priority %d (%s); running with normal scheduling\n",
                 service.c_str(), o.rt_priority, std::strerror(errno));
  }
}

std::unique_ptr<transport::Participant> makeParticipant(const std::string& service, const CommonOptions& o) {
  const transport::ParticipantOptions p = participantOptions(service, o);
  applySchedulingOrWarn(service, o);
  // A restarted service (systemd, sil --restart) reclaims the segments killed
  // ones left; port files are left to the supervisor or `holdfast shm clean`.
  transport::ShmCleanOptions clean;
  clean.ports = false;
  const transport::ShmCleanResult stale = transport::removeStaleSharedMemory(clean);
  if (!stale.removed.empty()) {
    spdlog::info("{}: removed {} stale Fast DDS shared-memory files ({:.1f} MB)", service, stale.removed.size(),
                 static_cast<double>(stale.bytes) / 1e6);
  }
  try {
    return std::make_unique<transport::Participant>(p);
  } catch (const transport::TransportError& e) {
    std::fprintf(stderr, "%s: %s\n", service.c_str(), e.what());
    std::exit(2);
  }
}

std::string controlProfile(const CommonOptions& o) { return o.realtime ? "realtime" : "lockstep"; }
std::string loggerProfile(const CommonOptions& o) { return o.realtime ? "logger_realtime" : "logger"; }
std::string loggerStatusProfile(const CommonOptions& o) { return o.realtime ? "logger_status_realtime" : "logger"; }
std::string statusProfile(const CommonOptions& o) { return o.realtime ? "status_realtime" : "lockstep"; }

void announceReady(const std::string& service) {
  std::cout << "READY " << service << std::endl;
  spdlog::info("{}: ready", service);
}

void announceStats(const std::string& service, const std::string& json, const transport::Participant& participant) {
  JsonWriter w;
  w.beginObject();
  for (const auto& [topic, n] : participant.writtenByTopic()) w.field(topic, n);
  w.endObject();
  std::string out = json;
  const size_t close = out.find_last_of('}');
  if (close == std::string::npos) throw std::logic_error("announceStats: not a JSON object: " + json);
  const bool empty = out.find_last_not_of(" \n", close - 1) == out.find('{');
  out.insert(close, std::string(empty ? "" : ",") + "\"written_by_topic\":" + w.str());
  std::cout << "STATS " << service << " " << out << std::endl;
}

std::string countersJson(const transport::ReaderCounters& c) {
  JsonWriter j;
  j.beginObject();
  j.field("received", c.received).field("accepted", c.accepted);
  j.field("dropped_non_finite", c.dropped_non_finite).field("dropped_out_of_order", c.dropped_out_of_order);
  j.field("dropped_out_of_range", c.dropped_out_of_range);
  j.field("dropped_overflow", c.dropped_overflow).field("lost", c.lost).field("liveliness_lost", c.liveliness_lost);
  j.endObject();
  return j.str();
}

}  // namespace holdfast::service
