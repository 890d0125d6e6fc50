#include "services/cli/log_data.h"

#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <future>
#include <system_error>
#include <unordered_map>

#include "common/config/loader.h"
#include "common/config/setup.h"
#include "common/transport/transport.h"
#include "idl/telemetry_convert.h"

namespace holdfast::cli {

std::vector<std::string> logFiles(const std::string& path) {
  std::vector<std::string> files{path};
  const size_t dot = path.rfind(".lcm");
  if (dot == std::string::npos || dot + 4 != path.size()) return files;
  const std::string stem = path.substr(0, dot);
  for (int i = 1; i < 100000; ++i) {
    const std::string next = stem + "." + std::to_string(i) + ".lcm";
    if (!std::filesystem::exists(next)) break;
    files.push_back(next);
  }
  return files;
}

double secondsBetween(int64_t a, int64_t b) {
  return b > a ? static_cast<double>(static_cast<long double>(b) - static_cast<long double>(a)) * 1e-6 : 0.0;
}

bool plausibleTimestamp(int64_t us) { return us >= 0 && us < 4102444800LL * 1000000LL; }

namespace {

// One protobuf message per type, parsed into again and again: a parse
// into a used message keeps its repeated fields' storage, so the log's
// 3000 navigation states (144 covariance entries each) do not allocate one
// each (issue #14: allocation and first-touch page faults were half of
// reading a 60 s log).
struct Parsers {
  telemetry::VehicleState vehicle_state;
  telemetry::Disturbance disturbance;
  telemetry::ThrustCommand thrust_command;
  telemetry::ActuatorCommand actuator_command;
  telemetry::ControllerStatus controller_status;
  telemetry::AllocatorStatus allocator_status;
  telemetry::Setpoint setpoint;
  telemetry::Event event;
  telemetry::NavigationState navigation_state;
  telemetry::Imu imu;
  telemetry::Attitude attitude;
  telemetry::Depth depth;
  telemetry::Dvl dvl;
  telemetry::PositionFix position_fix;
  telemetry::SensorSync sensor_sync;
  // What ReadOptions::controller_only converts into, again and again
  // (fromProto sets every field): ControllerLog keeps a part of each, so
  // the whole message need not be built, and its vectors allocated, per
  // event.
  msg::VehicleState vehicle_state_msg;
  msg::Disturbance disturbance_msg;
  msg::ThrustCommand thrust_command_msg;
  msg::ActuatorCommand actuator_command_msg;
  msg::ControllerStatus controller_status_msg;
  msg::AllocatorStatus allocator_status_msg;
  msg::NavigationState navigation_state_msg;
};

// The heap that the decoded log will fill, grown once by `bytes` and
// advised into transparent huge pages (what glibc's own tunable
// glibc.malloc.hugetlb=1 does, which can only be set in the environment
// before the process starts). Decoding a 60 s log touches about 19 MB of
// new heap, and first-touch faults of 4 KiB pages were half of reading it:
// with 2 MiB pages replay read the default job's log in 0.023-0.026 s
// instead of 0.047-0.052 s (issue #14). Only the main heap (brk), where
// readLog's containers live: allocations up to 32 MiB stay on it rather than
// in mappings of their own, and its free top, where they will go, is the
// range advised. Where THP is off ("never") the advice does nothing; where
// there is no brk heap (a sanitizer's allocator) nothing is advised. Not for
// the real-time services: a huge page fault can stall to compact memory,
// which an offline reader can afford.
void heapInHugePages(size_t bytes) {
#if defined(__GLIBC__) && defined(MADV_HUGEPAGE) && defined(M_TOP_PAD) && (__GLIBC__ > 2 || __GLIBC_MINOR__ >= 33)
  constexpr size_t kHuge = size_t{2} << 20, kOnHeap = size_t{32} << 20;
  bytes = std::min<size_t>((bytes + kHuge - 1) / kHuge * kHuge, size_t{1} << 30);
  if (bytes < 2 * kHuge) return;
  mallopt(M_MMAP_THRESHOLD, static_cast<int>(kOnHeap));
  mallopt(M_TRIM_THRESHOLD, static_cast<int>(bytes + kHuge));
  mallopt(M_TOP_PAD, static_cast<int>(bytes));
  if (mallinfo2().keepcost < bytes) {
    // A block larger than the heap's free top makes it grow by the block and
    // the pad; freed, the block goes back to the top, which is kept. Through
    // a volatile pointer, else the compiler drops the unused pair.
    static void* volatile grow;
    grow = std::malloc(std::min(mallinfo2().keepcost + kHuge, kOnHeap - kHuge));
    std::free(grow);
  }
  const void* brk = sbrk(0);
  if (brk == reinterpret_cast<void*>(-1)) return;
  const uintptr_t hi = reinterpret_cast<uintptr_t>(brk), top = mallinfo2().keepcost;  // the free top ends at brk
  if (top > hi) return;
  const uintptr_t start = (hi - top + kHuge - 1) / kHuge * kHuge, end = hi / kHuge * kHuge;
  if (end > start) madvise(reinterpret_cast<void*>(start), end - start, MADV_HUGEPAGE);  // advice: failure is harmless
#else
  (void)bytes;
#endif
}

template <typename P, typename M>
bool decodeInto(const std::string& data, P* p, M* out) {
  return p->ParseFromString(data) && telemetry::fromProto(*p, out);
}

// Decodes `data` as an M through the parser and hands it to `use`; false
// when it does not decode.
template <typename M, typename P, typename Use>
bool decodeAs(const std::string& data, P* parser, Use&& use) {
  M m;
  if (!decodeInto(data, parser, &m)) return false;
  use(std::move(m));
  return true;
}

// What a channel's events are decoded as.
enum class Kind {
  kSchema, kRun, kLogger, kVehicleState, kDisturbance, kThrustCommand, kActuatorCommand, kControllerStatus,
  kAllocatorStatus, kSetpoint, kEvent, kNavigationState, kImu, kAttitude, kDepth, kDvl, kPositionFix, kSensorSync,
  kVehicleStateTelemetry, kNotDecoded, kUnknown
};

Kind kindOf(const std::string& c, const ReadOptions& options) {
  namespace t = transport::topic;
  struct Named {
    const char* channel;
    Kind kind;
    bool sensor;  // decoded only with ReadOptions::sensors
  };
  static const Named kinds[] = {
      {telemetry::kSchemaChannel, Kind::kSchema, false},   {telemetry::kRunChannel, Kind::kRun, false},
      {telemetry::kLoggerChannel, Kind::kLogger, false},   {t::kVehicleState, Kind::kVehicleState, false},
      {t::kDisturbance, Kind::kDisturbance, false},        {t::kThrustCommand, Kind::kThrustCommand, false},
      {t::kActuatorCommand, Kind::kActuatorCommand, false}, {t::kControllerStatus, Kind::kControllerStatus, false},
      {t::kAllocatorStatus, Kind::kAllocatorStatus, false}, {t::kSetpoint, Kind::kSetpoint, false},
      {t::kEvent, Kind::kEvent, false},                    {t::kNavigationState, Kind::kNavigationState, false},
      {t::kImu, Kind::kImu, true},                         {t::kAttitude, Kind::kAttitude, true},
      {t::kDepth, Kind::kDepth, true},                     {t::kDvl, Kind::kDvl, true},
      {t::kPositionFix, Kind::kPositionFix, true},         {t::kSensorSync, Kind::kSensorSync, true},
      {t::kVehicleStateTelemetry, Kind::kVehicleStateTelemetry, true}};
  for (const Named& k : kinds) {
    if (c == k.channel) return k.sensor && !options.sensors ? Kind::kNotDecoded : k.kind;  // counted, not decoded
  }
  return Kind::kUnknown;
}

// The run's configuration as loadConfigText reads it, with its thruster
// count; null (and 16) when it does not load.
struct RecordedConfig {
  std::shared_ptr<config::LoadedConfig> config;
  int thrusters = 16;
};

RecordedConfig loadRecordedConfig(const std::string& text, const std::string& name) {
  RecordedConfig r;
  try {
    r.config = std::make_shared<config::LoadedConfig>(config::loadConfigText(text, name));
    r.thrusters = config::actuators(r.config->merged).count();
  } catch (const std::exception&) {
    r.config.reset();
    r.thrusters = 16;
  }
  return r;
}

// The steps' maps, sized by the thruster count of the run's configuration
// when the log has one so far (`r`), else 16.
void makeSteps(LogData* d, RecordedConfig r) {
  if (r.config) {
    d->thrusters_from = "the run's configuration";
    d->run_config = std::move(r.config);
  }
  d->thrusters = r.thrusters;
  d->steps = std::make_unique<service::StepAssembler>(r.thrusters);
}

// The name errors give the configuration that a log's run event holds.
std::string recordedConfigName(const LogData& d) { return d.files.front() + " (recorded configuration)"; }

void ensureSteps(LogData* d) {
  if (d->steps) return;
  makeSteps(d, d->have_run ? loadRecordedConfig(d->run.config_text(), recordedConfigName(*d)) : RecordedConfig{});
}

// Decodes events, in the order read, into one LogData.
class EventDecoder {
 public:
  EventDecoder(LogData* d, const ReadOptions& options) : d_(d), options_(options), ps_(std::make_unique<Parsers>()) {}
  void add(const telemetry::LogEvent& ev);
  // After the last event: the steps' maps (ensureSteps's, for
  // controller_only from the configuration parsed meanwhile).
  void finish();
  int thrustersSeen() const { return thrusters_seen_; }

 private:
  // A channel's kind and counts, looked up once per event (issue #14: each
  // event's channel was compared against every topic name, then looked up
  // in `channels`).
  struct Slot {
    Kind kind;
    ChannelInfo* info;
  };
  Slot& slot(const std::string& channel) {
    const auto it = slots_.find(channel);
    if (it != slots_.end()) return it->second;
    return slots_.emplace(channel, Slot{kindOf(channel, options_), &d_->channels[channel]}).first->second;
  }
  bool decode(Kind kind, const telemetry::LogEvent& ev);
  // A step's message: into the whole steps, or only what the controller's
  // replay keeps of it, converted into `reused`.
  template <typename M, typename P>
  bool step(const std::string& data, P* parser, M* reused) {
    if (options_.controller_only) {
      if (!decodeInto(data, parser, reused)) return false;
      d_->controller.add(*reused);
      return true;
    }
    return decodeAs<M>(data, parser, [this](M&& m) { d_->steps->add(std::move(m)); });
  }

  LogData* d_;
  ReadOptions options_;
  std::unique_ptr<Parsers> ps_;
  std::unordered_map<std::string, Slot> slots_;
  int thrusters_seen_ = 0;  // for a log without its run metadata
  // controller_only, where nothing read needs the thruster count: the run's
  // configuration parsed on another thread while the events are read (about
  // 3 ms of reading the default job's log on one core while the other
  // waited; issue #14). Started at the run event when no step's message
  // came before it, as ensureSteps would have parsed it at the first one.
  std::future<RecordedConfig> config_;
  bool stepped_ = false;  // a step's message came (controller_only)
};

void EventDecoder::finish() {
  if (!options_.controller_only) return;
  RecordedConfig r = config_.valid() ? config_.get() : RecordedConfig{};
  if (stepped_) makeSteps(d_, std::move(r));
}

void EventDecoder::add(const telemetry::LogEvent& ev) {
  LogData& d = *d_;
  ++d.events;
  if (d.events == 1 || ev.timestamp_us < d.first_us) d.first_us = ev.timestamp_us;
  if (d.events == 1 || ev.timestamp_us > d.last_us) d.last_us = ev.timestamp_us;
  if (!plausibleTimestamp(ev.timestamp_us)) ++d.implausible_timestamps;
  const Slot& s = slot(ev.channel);
  ChannelInfo& ci = *s.info;
  if (ci.events == 0 || ev.timestamp_us < ci.first_us) ci.first_us = ev.timestamp_us;
  if (ci.events == 0 || ev.timestamp_us > ci.last_us) ci.last_us = ev.timestamp_us;
  ++ci.events;
  if (!decode(s.kind, ev)) {
    ++ci.undecodable;
    ++d.undecodable;
  }
}

bool EventDecoder::decode(Kind kind, const telemetry::LogEvent& ev) {
  LogData& d = *d_;
  Parsers& ps = *ps_;
  switch (kind) {
    case Kind::kSchema: {
      if (!options_.check_schema) return true;
      telemetry::Decoder probe;
      const bool ok = probe.useSchema(ev.data, &d.schema_problem);
      d.have_schema = d.have_schema || ok;
      return ok;
    }
    case Kind::kRun: {
      telemetry::RunInfo r;
      const bool ok = r.ParseFromString(ev.data);
      if (ok && !d.have_run) {
        d.run = r;
        d.have_run = true;
        if (options_.controller_only && !stepped_) {
          config_ = std::async(std::launch::async, loadRecordedConfig, d.run.config_text(), recordedConfigName(d));
        }
      }
      return ok;
    }
    case Kind::kLogger: {
      telemetry::LoggerStats s;
      const bool ok = s.ParseFromString(ev.data);
      if (ok) d.logger_stats = s;
      return ok;
    }
    case Kind::kNotDecoded:
    case Kind::kUnknown:
      return true;
    default:
      break;
  }
  if (options_.controller_only) {
    stepped_ = true;  // finish() makes the steps' maps
  } else {
    ensureSteps(&d);  // the thruster count comes from the run's configuration when there is one
  }
  const std::string& b = ev.data;
  switch (kind) {
    case Kind::kVehicleState: return step(b, &ps.vehicle_state, &ps.vehicle_state_msg);
    case Kind::kDisturbance: return step(b, &ps.disturbance, &ps.disturbance_msg);
    case Kind::kThrustCommand:
      if (!step(b, &ps.thrust_command, &ps.thrust_command_msg)) return false;
      thrusters_seen_ = std::max(thrusters_seen_, std::min<int>(static_cast<int>(ps.thrust_command.thruster_count()), 16));
      return true;
    case Kind::kActuatorCommand: return step(b, &ps.actuator_command, &ps.actuator_command_msg);
    case Kind::kControllerStatus: return step(b, &ps.controller_status, &ps.controller_status_msg);
    case Kind::kAllocatorStatus: return step(b, &ps.allocator_status, &ps.allocator_status_msg);
    case Kind::kNavigationState: return step(b, &ps.navigation_state, &ps.navigation_state_msg);
    case Kind::kSetpoint:
      return decodeAs<msg::Setpoint>(b, &ps.setpoint, [&](msg::Setpoint&& m) { d.setpoints.emplace_back(ev.timestamp_us, m); });
    case Kind::kEvent:
      return decodeAs<msg::Event>(b, &ps.event, [&](msg::Event&& m) {
        d.vehicle_events.push_back({m.t_s(), m.kind().to_string(), m.detail().to_string()});
      });
    case Kind::kImu:
      return decodeAs<msg::Imu>(b, &ps.imu, [&](msg::Imu&& m) { d.sensors[m.step()].imu.push_back(m); });
    case Kind::kAttitude:
      return decodeAs<msg::Attitude>(b, &ps.attitude, [&](msg::Attitude&& m) { d.sensors[m.step()].attitude.push_back(m); });
    case Kind::kDepth:
      return decodeAs<msg::Depth>(b, &ps.depth, [&](msg::Depth&& m) { d.sensors[m.step()].depth.push_back(m); });
    case Kind::kDvl: return decodeAs<msg::Dvl>(b, &ps.dvl, [&](msg::Dvl&& m) { d.sensors[m.step()].dvl.push_back(m); });
    case Kind::kPositionFix:
      return decodeAs<msg::PositionFix>(b, &ps.position_fix, [&](msg::PositionFix&& m) { d.sensors[m.step()].fix.push_back(m); });
    case Kind::kSensorSync:
      return decodeAs<msg::SensorSync>(b, &ps.sensor_sync, [&](msg::SensorSync&& m) { d.sensors[m.step()].sync = m; });
    case Kind::kVehicleStateTelemetry:
      return decodeAs<msg::VehicleState>(b, &ps.vehicle_state, [](msg::VehicleState&&) {});
    default:
      return true;
  }
}

}  // namespace

LogData readLog(const std::string& path, const ReadOptions& options) {
  LogData d;
  d.files = logFiles(path);
  // The decoded steps take about 1.5 times the log's size (3 with the sensors).
  size_t log_bytes = 0;
  for (const auto& file : d.files) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(file, ec);
    if (!ec) log_bytes += static_cast<size_t>(size);
  }
  heapInHugePages(log_bytes * (options.sensors ? 3 : 2));
  EventDecoder decoder(&d, options);
  telemetry::LogEvent ev;
  for (const auto& file : d.files) {
    telemetry::LogReader reader(file);
    while (reader.next(&ev)) decoder.add(ev);
    d.reports.push_back(reader.report());
  }
  decoder.finish();
  const int thrusters_seen = decoder.thrustersSeen();
  if (!d.steps) d.steps = std::make_unique<service::StepAssembler>(d.thrusters > 0 ? d.thrusters : 16);
  if (d.thrusters_from.empty() && thrusters_seen > 0) {
    d.thrusters = thrusters_seen;
    d.thrusters_from = "its thrust commands";
    d.steps->setThrusters(thrusters_seen);
  }
  return d;
}

std::string describeReports(const LogData& d) {
  std::string out;
  for (const auto& r : d.reports) {
    out += "  " + r.summary() + "\n";
    for (const auto& p : r.problems) out += "    " + p + "\n";
  }
  return out;
}

}  // namespace holdfast::cli
