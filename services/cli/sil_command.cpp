// holdfast sil: the five processes of the design on one machine, talking
// only over Fast DDS. Starts them as its own children on a fresh domain,
// waits for discovery, runs the scenario, stops them, and prints the same
// summary as `sim` plus per-process exit status and DDS figures.
#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <thread>

#include "common/config/check.h"
#include "common/config/overrides.h"
#include "common/config/setup.h"
#include "common/sim/closed_loop.h"
#include "common/sim/report.h"
#include "common/transport/domain.h"
#include "common/util/install_layout.h"
#include "common/util/json.h"
#include "services/cli/commands.h"
#include "common/sim/operator.h"
#include "services/cli/log_data.h"
#include "services/cli/recorder.h"
#include "services/cli/run_common.h"
#include "services/cli/supervisor.h"
#include "services/common/service.h"

namespace holdfast::cli {

namespace {

// The SIL's operator in real time: a heartbeat at 2 Hz unless --inject link
// cuts it, and --inject estop's E-stop at its time (wall seconds since the
// plant started, which is sim time in real time).
class SilOperator {
 public:
  SilOperator(const transport::ParticipantOptions& po, std::vector<sim::Injection> injections)
      : participant_(std::make_unique<transport::Participant>(po)),
        writer_(participant_->writer<msg::OperatorCommand>(transport::topic::kOperatorCommand, "operator")),
        injections_(std::move(injections)),
        epoch_(static_cast<uint64_t>(std::chrono::system_clock::now().time_since_epoch().count())) {}

  void tick(double t) {
    for (size_t i = 0; i < injections_.size(); ++i) {
      if (injections_[i].ops == sim::OpsFault::kEstop && t >= injections_[i].start_s && !estop_sent_[i]) {
        estop_sent_[i] = true;
        send(ops::CommandKind::kEstop);
      }
    }
    if (t < next_heartbeat_) return;
    next_heartbeat_ = t + 0.5;
    if (!sim::opsFaultActive(injections_, sim::OpsFault::kLink, t)) send(ops::CommandKind::kHeartbeat);
  }

 private:
  void send(ops::CommandKind kind) {
    msg::OperatorCommand c;
    c.kind(static_cast<uint8_t>(kind));
    c.source(sim::LockstepOperator::kSource);
    c.epoch(epoch_);
    c.sequence_number(++sequence_);
    c.step(-1);
    c.stamp_ns(static_cast<long long>(std::chrono::system_clock::now().time_since_epoch().count()));
    writer_->write(c);
  }

  std::unique_ptr<transport::Participant> participant_;
  std::unique_ptr<transport::Writer<msg::OperatorCommand>> writer_;
  std::vector<sim::Injection> injections_;
  std::map<size_t, bool> estop_sent_;
  uint64_t epoch_;
  uint64_t sequence_ = 0;
  double next_heartbeat_ = 0.0;
};

std::atomic<bool> g_interrupted{false};
extern "C" void onInterrupt(int) { g_interrupted = true; }

struct SilFlags {
  RunFlags run;
  bool realtime = false;
  int domain = -1;
  bool restart = false;
  std::string dds_profile;
  std::string secure_dir;
  bool no_operator = false;  // real time: the supervisor sends no heartbeat (the topside's operator does)
  double stall_timeout_s = 20.0;
  std::string records_from = "auto";  // auto | supervisor | log: where the summary's records come from
  int rt_priority = 0;
  std::string pin = "auto";  // issue #14: each service's threads on one CPU
  // Issue #13: the link to a topside, through holdfast-link (started when
  // an address is given here or in HOLDFAST_LINK_PEERS).
  std::vector<std::string> link_peers;
  std::vector<std::string> link_interfaces;
};

// --pin auto (issue #14): every thread of a service on one CPU, the services
// dealt round the CPUs in the control chain's order, so that consecutive
// hops alternate CPUs. A sample's wake of the service's own loop is then a
// wake on the same CPU, not a cross-CPU one (the likely reason): lockstep 6.4-6.9 -> 7.7-8.0x on
// this 2-CPU machine (docs/sil.md). One CPU: nothing pinned.
std::map<std::string, int> servicesOnCpus(const std::vector<int>& cpus) {
  std::map<std::string, int> out;
  if (cpus.size() < 2) return out;
  const char* order[] = {"holdfast-plant", "holdfast-navigator", "holdfast-controller", "holdfast-allocator",
                         "holdfast-disturbance", "holdfast-logger", "holdfast-link"};
  size_t i = 0;
  for (const char* svc : order) out[svc] = cpus[i++ % cpus.size()];
  return out;
}

// Every thread of this process on CPU `cpu` (threads made later inherit it).
void pinThreads(int cpu) {
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(cpu, &one);
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    const pid_t tid = static_cast<pid_t>(std::atoll(e.path().filename().c_str()));
    if (tid > 0 && sched_setaffinity(tid, sizeof one, &one) != 0) {
      std::fprintf(stderr, "holdfast sil: warning: cannot pin thread %d to CPU %d: %s\n", static_cast<int>(tid), cpu, std::strerror(errno));
    }
  }
}

// A number from a child's STATS JSON ("key":value), or NaN.
double statNumber(const std::string& json, const std::string& key) {
  const std::string k = "\"" + key + "\":";
  double total = 0.0;
  bool found = false;
  for (size_t pos = json.find(k); pos != std::string::npos; pos = json.find(k, pos + 1)) {
    const char* p = json.c_str() + pos + k.size();
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end != p) {
      total += v;
      found = true;
    }
  }
  return found ? total : std::nan("");
}

// A child's STATS "written_by_topic" object (announceStats): samples written, by topic.
std::map<std::string, long long> writtenCounts(const std::string& json) {
  std::map<std::string, long long> out;
  const std::string k = "\"written_by_topic\":{";
  const size_t at = json.find(k);
  if (at == std::string::npos) return out;
  size_t pos = at + k.size();
  while (pos < json.size() && json[pos] == '"') {
    const size_t end = json.find('"', pos + 1);
    if (end == std::string::npos || end + 1 >= json.size() || json[end + 1] != ':') break;
    const char* p = json.c_str() + end + 2;
    char* stop = nullptr;
    const long long n = std::strtoll(p, &stop, 10);
    if (stop == p) break;
    out[json.substr(pos + 1, end - pos - 1)] = n;
    pos = static_cast<size_t>(stop - json.c_str());
    if (pos < json.size() && json[pos] == ',') ++pos;
  }
  return out;
}

int runSil(const SilFlags& f) {
  config::LoadedConfig lc;
  sim::RunSetup setup;
  try {
    lc = config::loadForRun(f.run.config_file, f.run.profile, f.run.overrides);
    setup = sim::makeRunSetup(lc.merged);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "holdfast sil: %s\n", e.what());
    return 2;
  }
  const config::Config& c = lc.merged;
  try {
    setup.injections = parseInjections(f.run, setup);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "holdfast sil: %s\n", e.what());
    return 2;
  }
  transport::DomainLock domain_lock = transport::DomainLock::reserve(f.domain);
  const int domain = domain_lock.held() ? domain_lock.domain() : -1;
  if (domain < 0) {
    std::fprintf(stderr, "holdfast sil: %s\n",
                 f.domain >= 0 ? ("--domain " + std::to_string(f.domain) + " is in use by another Holdfast run").c_str()
                               : "no free DDS domain in 1..200");
    return 2;
  }
  // Fast DDS files killed processes left in /dev/shm (docs/sil.md, "No
  // residue"): reclaimed before the run, and again when this function
  // returns, after every child and the recorder's participant have gone.
  const auto reclaim = [domain](const char* when) {
    transport::ShmCleanOptions clean;
    clean.own_domain = domain;
    const transport::ShmCleanResult r = transport::removeStaleSharedMemory(clean);
    if (!r.removed.empty()) {
      std::fprintf(stderr, "holdfast sil: %s: removed %zu stale Fast DDS shared-memory files (%.1f MB) left by killed processes\n",
                   when, r.removed.size(), static_cast<double>(r.bytes) / 1e6);
    }
    if (!r.error.empty()) std::fprintf(stderr, "holdfast sil: warning: cannot remove %s\n", r.error.c_str());
  };
  reclaim("before the run");
  struct AtExit {
    std::function<void()> f;
    ~AtExit() { f(); }
  } reclaim_after{[&reclaim] { reclaim("after the run"); }};
  sim::RunInfo info = runInfo("sil", f.run, lc, setup);
  info.mode = f.realtime ? "sil-realtime" : "sil";
  const std::string dir = makeRunDir(info.run_id);
  info.output_dir = dir;
  // Every process reads the same, fully merged configuration.
  const std::string config_path = dir + "/config.pbtxt";
  writeText(config_path, lc.mergedText());
  for (const auto& p : config::checkConfig(lc, "").problems) std::fprintf(stderr, "holdfast sil: warning: %s\n", p.c_str());

  // The recorder joins first, so it sees step 0.
  transport::ParticipantOptions po;
  po.domain = domain;
  po.name = "holdfast-sil";
  po.profiles_file = f.dds_profile.empty() ? sourcePath("deploy/dds/sil.xml") : f.dds_profile;
  po.security_dir = f.secure_dir;
  po.log_warnings = false;  // the services' warnings are in their logs
  std::unique_ptr<transport::Participant> participant;
  std::unique_ptr<Recorder> recorder;
  try {
    participant = std::make_unique<transport::Participant>(po);
    recorder = std::make_unique<Recorder>(*participant, f.realtime, static_cast<int>(setup.allocator.s.cols()));
  } catch (const transport::TransportError& e) {
    std::fprintf(stderr, "holdfast sil: %s\n", e.what());
    return 2;
  }
  // Real time: the supervisor is the operator (docs/operations.md), with the
  // operator's identity under --secure (only it may publish commands). In
  // lockstep the controller simulates the link itself (common/sim/operator.h).
  std::unique_ptr<SilOperator> sil_operator;
  if (f.realtime && !f.no_operator) {
    transport::ParticipantOptions oo = po;
    oo.name = "holdfast-operator";
    try {
      sil_operator = std::make_unique<SilOperator>(oo, setup.injections);
    } catch (const transport::TransportError& e) {
      std::fprintf(stderr, "holdfast sil: the operator's participant: %s\n", e.what());
      return 2;
    }
  }

  struct sigaction sa {};
  sa.sa_handler = onInterrupt;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  Supervisor sup;
  const std::string bin = util::executableDirectory();
  const std::map<std::string, int> cpu_of = f.pin == "auto" ? servicesOnCpus(service::allowedCpus()) : std::map<std::string, int>{};
  const auto common = [&](const std::string& svc) {
    std::vector<std::string> a{bin + "/" + svc, "--config", config_path, "--domain", std::to_string(domain),
                               "--dds-profile", po.profiles_file, "--run-id", info.run_id};
    if (f.realtime) a.push_back("--realtime");
    if (f.rt_priority > 0 && svc != "holdfast-logger" && svc != "holdfast-link") a.insert(a.end(), {"--rt-priority", std::to_string(f.rt_priority)});
    if (const auto it = cpu_of.find(svc); it != cpu_of.end()) a.insert(a.end(), {"--cpu", std::to_string(it->second)});
    if (!f.secure_dir.empty()) {
      a.push_back("--secure");
      a.push_back(f.secure_dir);
    }
    return a;
  };
  std::vector<std::string> services{"holdfast-logger", "holdfast-disturbance", "holdfast-allocator", "holdfast-controller",
                                    "holdfast-navigator", "holdfast-plant"};
  const std::vector<std::string> link_peers = f.link_peers.empty() ? transport::listFromEnvironment("HOLDFAST_LINK_PEERS") : f.link_peers;
  if (!link_peers.empty()) services.insert(services.begin() + 1, "holdfast-link");
  for (const std::string& svc : services) {
    Child ch;
    ch.name = svc;
    ch.argv = common(svc);
    ch.log_file = dir + "/" + svc + ".log";
    if (ch.name == "holdfast-plant") {
      // The readers of the true state: disturbance, logger, this recorder,
      // and the navigator when it passes the truth through (sensors ideal).
      ch.argv.insert(ch.argv.end(), {"--wait-subscribers", setup.realistic_sensors ? "3" : "4", "--start-signal"});
      for (const auto& in : f.run.injections) ch.argv.insert(ch.argv.end(), {"--inject", in});
    }
    if (ch.name == "holdfast-logger") {
      ch.stop_last = true;  // it takes the others' last samples as they exit
      ch.argv.insert(ch.argv.end(), {"--out", dir + "/holdfast.lcm", "--profile-name", info.profile, "--mode", info.mode});
      // Part of the start gate: the first step of every topic is in the log.
      namespace t = transport::topic;
      std::string topics = std::string(t::kVehicleState) + "," + t::kDisturbance + "," + t::kThrustCommand + "," +
                           t::kActuatorCommand + "," + t::kControllerStatus + "," + t::kAllocatorStatus + "," +
                           t::kNavigationState + "," + t::kEvent + "," + t::kVehicleHealth;
      if (setup.realistic_sensors) {
        for (const char* s : {t::kImu, t::kAttitude, t::kDepth, t::kDvl, t::kPositionFix, t::kSensorSync}) topics += std::string(",") + s;
      }
      ch.argv.insert(ch.argv.end(), {"--wait-writers", topics});
    }
    if (ch.name == "holdfast-link") {
      for (const auto& a : link_peers) ch.argv.insert(ch.argv.end(), {"--link-peer", a});
      for (const auto& a : f.link_interfaces) ch.argv.insert(ch.argv.end(), {"--link-interface", a});
    }
    if (ch.name == "holdfast-controller") {
      for (const auto& in : f.run.injections) ch.argv.insert(ch.argv.end(), {"--inject", in});
    }
    if (ch.name == "holdfast-allocator") {
      for (const auto& fail : f.run.failures) ch.argv.insert(ch.argv.end(), {"--fail-thruster", fail});
      for (const auto& in : f.run.injections) ch.argv.insert(ch.argv.end(), {"--inject", in});
    }
    sup.add(std::move(ch));
  }
  try {
    for (auto& ch : sup.children()) sup.start(&ch);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "holdfast sil: %s\n", e.what());
    return 1;
  }
  {
    JsonWriter j;
    j.beginObject();
    j.field("holdfast-sil", static_cast<long long>(getpid()));
    for (const auto& ch : sup.children()) j.field(ch.name, static_cast<long long>(ch.pid));
    j.endObject();
    writeText(dir + "/pids.json", j.str() + "\n");
  }
  std::fprintf(stderr, "holdfast sil: run %s on DDS domain %d, %s; logs in %s\n", info.run_id.c_str(), domain,
               f.realtime ? "real time (50 Hz)" : "lockstep", dir.c_str());
  if (!cpu_of.empty()) {
    std::string pins;
    for (const auto& ch : sup.children()) {
      if (const auto it = cpu_of.find(ch.name); it != cpu_of.end()) pins += (pins.empty() ? "" : ", ") + ch.name.substr(9) + " " + std::to_string(it->second);
    }
    // The supervisor (its recorder reads every step) beside the logger, off
    // the plant's CPU: lockstep 7.3-7.8 -> 7.9-8.1x by hand (docs/sil.md).
    const int own = cpu_of.at("holdfast-logger");
    pinThreads(own);
    std::fprintf(stderr, "holdfast sil: each service on one CPU (--pin off: anywhere): %s; supervisor %d\n", pins.c_str(), own);
  }

  // Discovery: every child READY and the recorder matched.
  const auto ready_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(40);
  while (!(sup.allReady() && recorder->matched())) {
    sup.poll(std::chrono::milliseconds(20));
    recorder->drain();
    if (!sup.died().empty() || g_interrupted || std::chrono::steady_clock::now() > ready_deadline) {
      for (const Child* d : sup.died()) {
        std::fprintf(stderr, "holdfast sil: %s exited during start-up (%s %d; see %s)\n", d->name.c_str(),
                     d->signal != 0 ? "signal" : "exit", d->signal != 0 ? d->signal : d->exit_code, d->log_file.c_str());
      }
      if (std::chrono::steady_clock::now() > ready_deadline) std::fprintf(stderr, "holdfast sil: discovery did not complete within 40 s\n");
      sup.stopAll(std::chrono::milliseconds(3000));
      return g_interrupted ? 130 : 1;
    }
  }
  const double dt = c.control().sample_period_s();
  const long long total = std::llround(setup.scenario.duration_s / dt);
  sup.signal("holdfast-plant", SIGUSR1);
  const auto t_start = std::chrono::steady_clock::now();
  auto last_progress = t_start, last_step_change = t_start;
  long long last_step = -1, progress_bucket = -1, last_progress_step = -1;
  int exit_rc = 0;
  std::vector<std::string> restarted;
  for (;;) {
    sup.poll(std::chrono::milliseconds(10));
    const long long k = recorder->drain();
    const auto now = std::chrono::steady_clock::now();
    if (sil_operator) sil_operator->tick(std::chrono::duration<double>(now - t_start).count());
    if (k != last_step) {
      last_step = k;
      last_step_change = now;
    }
    // A progress line in place on a terminal; one line per 10 simulated
    // seconds otherwise (CI logs), and one at the last step.
    const bool tty = isatty(STDERR_FILENO) != 0;
    const bool tick = tty ? now - last_progress > std::chrono::milliseconds(250)
                          : k >= 0 && (k / static_cast<long long>(std::llround(10.0 / dt)) != progress_bucket ||
                                       (k == total && last_progress_step != total));
    if (tick) {
      last_progress = now;
      last_progress_step = k;
      progress_bucket = k / static_cast<long long>(std::llround(10.0 / dt));
      const model::State x = recorder->newestState();
      const model::Vec6 e = model::poseError(x.head<6>(), setup.scenario.setpoint_eta);
      int alive = 0;
      for (const auto& ch : sup.children()) alive += ch.running ? 1 : 0;
      std::fprintf(stderr, "%sholdfast sil: t = %6.2f / %.1f s   position error %7.3f m   %d/%zu processes   %s",
                   tty ? "\r" : "", static_cast<double>(std::max(k, 0LL)) * dt, setup.scenario.duration_s,
                   e.head<3>().norm(), alive, sup.children().size(), tty ? "" : "\n");
      std::fflush(stderr);
    }
    const Child* plant = sup.find("holdfast-plant");
    if (!plant->running) break;  // finished (or died)
    if (g_interrupted) {
      std::fprintf(stderr, "\nholdfast sil: interrupted; stopping the processes\n");
      sup.stopAll(std::chrono::milliseconds(3000));
      return 130;
    }
    for (auto& ch : sup.children()) {
      if (!ch.running && !ch.expected_exit && ch.name != "holdfast-plant" && f.restart && ch.restarts < 5) {
        std::fprintf(stderr, "\nholdfast sil: %s died (%s %d); restarting it\n", ch.name.c_str(),
                     ch.signal ? "signal" : "exit", ch.signal ? ch.signal : ch.exit_code);
        restarted.push_back(ch.name);
        // A restarted controller resumes the allocator's mode (an E-stop
        // stays latched): told so, it waits for the allocator's status.
        if (ch.name == "holdfast-controller" && ch.restarts == 0) ch.argv.push_back("--restarted");
        ++ch.restarts;
        ch.exit_code = -1;
        ch.signal = 0;
        sup.start(&ch);
      }
    }
    if (now - last_step_change > std::chrono::duration<double>(f.stall_timeout_s)) {
      // Say what the run was waiting for (issue #10: a stalled run once showed up only as a failed fixture).
      std::fprintf(stderr, "\nholdfast sil: no progress for %.0f s at step %lld (newest steps seen: %s; %lld samples dropped); stopping\n",
                   f.stall_timeout_s, k, recorder->lastSteps().c_str(), recorder->dropped());
      exit_rc = 1;
      break;
    }
  }
  // Let the last samples reach the recorder and the logger, then stop the rest.
  for (int i = 0; i < 20; ++i) {
    sup.poll(std::chrono::milliseconds(10));
    recorder->drain();
  }
  sup.stopAll(std::chrono::milliseconds(5000));
  recorder->drain();
  std::fprintf(stderr, "\n");

  model::State final_state;
  bool have_final = false;
  const bool optimizer = control::usesOptimizer(setup.controller.kind);
  auto records = recorder->steps().records(total, setup.scenario.setpoint_eta, optimizer, &final_state, &have_final);
  std::vector<ops::Event> events = recorder->events();
  // The supervisor's own view can fall behind on a loaded machine: its
  // readers do not hold up the loop, and what the writers no longer keep is
  // gone (CI, under a CPU hog on every core: 1066 of 3000 steps, while the
  // logger had every sample). Then the logger's log, whole, gives the records.
  const Child* logger = sup.find("holdfast-logger");
  const bool from_log_wanted = f.records_from == "log" ||
                               (f.records_from == "auto" && static_cast<long long>(records.size()) != total);
  if (from_log_wanted && logger != nullptr && logger->exit_code == 0 && logger->restarts == 0) {
    const std::string log_path = dir + "/holdfast.lcm";
    try {
      ReadOptions ro;
      ro.sensors = false;  // the records and the events are all the summary takes
      const LogData d = readLog(log_path, ro);
      model::State log_final;
      bool log_have_final = false;
      auto from_log = d.steps->records(total, setup.scenario.setpoint_eta, optimizer, &log_final, &log_have_final);
      if (from_log.size() > records.size() || f.records_from == "log") {
        std::fprintf(stderr, "holdfast sil: the supervisor's own view has %zu of %lld steps%s; the summary is from the "
                     "logger's %s, which has %zu\n", records.size(), total,
                     f.records_from == "log" ? " (--records-from log)" : " (it fell behind)", log_path.c_str(), from_log.size());
        records = std::move(from_log);
        final_state = log_final;
        have_final = log_have_final;
        events = d.vehicle_events;
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "holdfast sil: the supervisor's own view is incomplete, and %s cannot be read: %s\n",
                   log_path.c_str(), e.what());
    }
  } else if (from_log_wanted) {
    std::fprintf(stderr, "holdfast sil: the summary is from the supervisor's own view (%zu of %lld steps): the logger %s, "
                 "so its log is not whole\n", records.size(), total,
                 logger == nullptr ? "did not run" : logger->restarts > 0 ? "was restarted" : "did not exit 0");
  }
  const Child* plant = sup.find("holdfast-plant");
  const double wall = statNumber(plant->stats, "wall_s");
  sim::Metrics m = sim::computeMetrics(records, final_state, dt, setup.tolerances,
                                       std::isfinite(wall) ? wall : std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count());
  sim::addNavigationMetrics(&m, records, dt, setup.holdWindow());
  m.events = events;
  if (!records.empty()) {
    const sim::StepRecord& last = records.back();
    m.vehicle_mode_final = ops::modeLabel(static_cast<ops::VehicleMode>(last.vehicle_mode),
                                          static_cast<ops::FailsafeAction>(last.failsafe_action));
  }
  // DDS figures from every process's STATS, and the recorder's own.
  long long dropped = recorder->dropped(), lost = 0;
  for (const auto& ch : sup.children()) {
    const double d = statNumber(ch.stats, "dropped_non_finite") + statNumber(ch.stats, "dropped_out_of_order") +
                     statNumber(ch.stats, "dropped_out_of_range") + statNumber(ch.stats, "dropped_overflow");
    if (std::isfinite(d)) dropped += static_cast<long long>(d);
    const double l = statNumber(ch.stats, "lost");
    if (std::isfinite(l)) lost += static_cast<long long>(l);
  }
  // What the logger's readers cannot count as lost: samples that never
  // reached them (a writer that went before a frozen logger read its last
  // samples: common/transport, Writer's destructor; a best-effort sample
  // dropped at the end, with no later one to show the gap). Every service
  // says what it wrote, by topic (STATS "written_by_topic"); what the logger neither
  // received nor counted as lost is counted here, topic by topic.
  std::map<std::string, long long> missing;
  if (logger != nullptr && logger->exit_code == 0 && logger->restarts == 0) {
    std::map<std::string, long long> written;
    std::map<std::string, std::string> writers;
    for (const auto& ch : sup.children()) {
      if (&ch == logger) continue;
      for (const auto& [topic, n] : writtenCounts(ch.stats)) {
        written[topic] += n;
        writers[topic] += (writers[topic].empty() ? "" : ", ") + ch.name;
      }
    }
    for (const auto& [topic, n] : written) {
      const size_t at = logger->stats.find("\"" + topic + "\":{");
      if (at == std::string::npos) continue;  // a topic the logger does not record
      const std::string counters = logger->stats.substr(at, logger->stats.find('}', at) - at);
      const double received = statNumber(counters, "received"), counted = statNumber(counters, "lost");
      if (!std::isfinite(received) || !std::isfinite(counted)) continue;
      const long long short_by = n - static_cast<long long>(received) - static_cast<long long>(counted);
      if (short_by <= 0) continue;
      std::fprintf(stderr, "holdfast sil: the logger received %lld of the %lld samples of %s that %s wrote: the rest "
                   "never reached it (counted as lost)\n", static_cast<long long>(received), n, topic.c_str(),
                   writers[topic].c_str());
      missing[topic] = short_by;
      lost += short_by;
    }
  }
  m.dropped_messages = dropped;
  const double late = statNumber(plant->stats, "late_commands");
  const double p50 = statNumber(plant->stats, "latency_ms_p50"), p99 = statNumber(plant->stats, "latency_ms_p99");
  const bool complete = have_final && static_cast<long long>(records.size()) == total;

  JsonWriter x;
  x.beginObject();
  x.key("domain").value(domain);
  x.key("complete").value(complete);
  x.field("log", dir + "/holdfast.lcm");
  x.key("processes").beginArray();
  for (const auto& ch : sup.children()) {
    x.beginObject();
    x.field("name", ch.name).field("pid", static_cast<long long>(ch.pid));
    x.key("exit_code");
    ch.exit_code >= 0 ? x.value(ch.exit_code) : x.null();
    x.key("signal");
    ch.signal ? x.value(ch.signal) : x.null();
    const bool died = !ch.expected_exit && (ch.signal != 0 || ch.exit_code != 0);
    x.field("died", died || ch.restarts > 0).field("restarts", ch.restarts).field("cpu_s", ch.cpu_s).field("log", ch.log_file);
    x.key("stats");
    ch.stats.empty() ? x.null() : x.raw(ch.stats);
    x.endObject();
  }
  x.endArray();
  x.key("dds").beginObject();
  x.field("dropped", dropped).field("lost", lost);
  x.key("never_reached_logger").beginObject();  // by topic; in `lost`
  for (const auto& [topic, n] : missing) x.field(topic, n);
  x.endObject();
  x.key("late_commands");
  std::isfinite(late) ? x.value(static_cast<long long>(late)) : x.null();
  x.endObject();
  x.key("latency_ms_p50");
  f.realtime && std::isfinite(p50) ? x.value(p50) : x.null();
  x.key("latency_ms_p99");
  f.realtime && std::isfinite(p99) ? x.value(p99) : x.null();
  x.endObject();
  const std::string extra = x.str().substr(1, x.str().size() - 2);  // fields to add to the summary

  const std::string csv = dir + "/sim.csv", summary = dir + "/summary.json";
  writeCsvFile(csv, records, setup.thruster_names);
  if (!f.run.csv.empty()) writeCsvFile(f.run.csv, records, setup.thruster_names);
  const std::string json = sim::summaryJson(info, m, extra);
  writeText(summary, json + "\n");
  if (!f.run.no_plot && !records.empty()) plotRun(csv, summary, dir + "/plot.png");

  bool any_died = false;
  for (const auto& ch : sup.children()) {
    if ((!ch.expected_exit && (ch.signal != 0 || ch.exit_code != 0)) || ch.restarts > 0) any_died = true;
  }
  if (f.run.json) {
    std::cout << json << "\n";
  } else {
    std::cout << sim::summaryText(info, m);
    std::printf("  processes:\n");
    for (const auto& ch : sup.children()) {
      const bool died = !ch.expected_exit && (ch.signal != 0 || ch.exit_code != 0);
      std::string how = ch.signal ? "killed by signal " + std::to_string(ch.signal)
                                  : "exit " + std::to_string(ch.exit_code);
      if (ch.expected_exit && ch.signal == 0) how += " (stopped)";
      std::printf("    %-22s %-30s%s%s\n", ch.name.c_str(), how.c_str(), died ? "  DIED" : "",
                  ch.restarts ? ("  restarted " + std::to_string(ch.restarts) + "x").c_str() : "");
    }
    std::printf("  DDS: %lld dropped, %lld lost, %s late commands\n", dropped, lost,
                std::isfinite(late) ? std::to_string(static_cast<long long>(late)).c_str() : "n/a");
    if (f.realtime) {
      std::printf("  latency state -> actuator command: p50 %.3f ms, p99 %.3f ms\n", p50, p99);
    }
    if (!complete) std::printf("  the run did not complete all %lld steps\n", total);
    std::printf("  log: %s/holdfast.lcm\n", dir.c_str());
  }
  std::fprintf(stderr, "holdfast sil: wrote %s (sim.csv, summary.json%s, <process>.log)\n", dir.c_str(),
               f.run.no_plot ? "" : ", plot.png");
  if (exit_rc != 0) return exit_rc;
  return any_died || !complete ? 1 : 0;
}

}  // namespace

void addSilCommand(CLI::App& root, std::vector<Command>& out) {
  auto f = std::make_shared<SilFlags>();
  CLI::App* s = root.add_subcommand(
      "sil", "The distributed SIL: plant, disturbance, controller, allocator and logger as separate processes over "
             "Fast DDS. Writes runs/<run id>/ and prints the same summary as `sim`.");
  addRunFlags(s, &f->run);
  s->add_flag("--realtime", f->realtime, "Step the plant on a 50 Hz monotonic timer (default: lockstep)");
  s->add_option("--domain", f->domain, "DDS domain id (default: a free one, chosen at random)")->check(CLI::Range(0, 232));
  s->add_flag("--restart", f->restart, "Restart a service that dies (not the plant), as systemd would");
  s->add_option("--dds-profile", f->dds_profile, "Fast DDS QoS XML (default deploy/dds/sil.xml)");
  s->add_flag("--no-operator", f->no_operator,
              "Real time: the supervisor is not the operator (no heartbeat, no estop injection): a topside "
              "operator sends them (split deployment, deploy/netns/split-test)");
  s->add_option("--secure", f->secure_dir, "DDS Security directory from deploy/security/make-pki");
  s->add_option("--rt-priority", f->rt_priority,
                "SCHED_FIFO priority for plant, disturbance, controller and allocator (needs root or CAP_SYS_NICE)")
      ->check(CLI::Range(0, 99));
  s->add_option("--pin", f->pin,
                "auto: each service's threads on one CPU, the services dealt round the CPUs this process may use "
                "(needs 2 or more); off: wherever the kernel puts them")
      ->check(CLI::IsMember({"auto", "off"}))
      ->capture_default_str();
  s->add_option("--link-peer", f->link_peers,
                 "Split deployment: the topside's IPv4 address; starts holdfast-link, the vehicle's one participant on "
                 "the link (default $HOLDFAST_LINK_PEERS; use with --dds-profile deploy/dds/vehicle.xml)")
      ->delimiter(',');
  s->add_option("--link-interface", f->link_interfaces,
                "This computer's IPv4 address on the link (default $HOLDFAST_LINK_INTERFACE)")
      ->delimiter(',');
  s->add_option("--records-from", f->records_from,
                 "Where the summary, CSV and plot come from: auto (the supervisor's own view, or the logger's log "
                 "when that view missed samples), supervisor, log")
      ->check(CLI::IsMember({"auto", "supervisor", "log"}))
      ->capture_default_str();
  s->add_option("--stall-timeout", f->stall_timeout_s, "Stop when no step completes for this long, s")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  out.push_back({s, [f] { return runSil(*f); }});
}

}  // namespace holdfast::cli
