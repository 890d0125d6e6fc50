// One subscribed topic, drained as Protobuf: the logger writes each sample
// to its log; the station (issue #13) also logs it, shows it in the console
// and forwards it to Foxglove. Never blocks the publisher: the reader's
// queue is bounded, and overflow is counted as dropped.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/telemetry/log_writer.h"
#include "common/transport/transport.h"
#include "idl/telemetry_convert.h"
#include "services/common/service.h"

namespace holdfast::service {

// Where a drained sample goes: its topic, when it arrived, its Protobuf
// encoding. True when it was kept (counted as written).
using SampleSink = std::function<bool(const std::string& topic, Clock::time_point arrived, const std::string& bytes)>;

struct Channel {
  std::string topic;
  std::function<long long(const SampleSink&)> drain;  // samples kept
  std::function<transport::ReaderCounters()> counters;
  std::function<int()> matched_writers;
  long long written = 0;
};

// The system-clock microseconds of a steady-clock arrival time.
int64_t toWallMicros(Clock::time_point arrived);

// Subscribes `topic` with the QoS profile `qos`; `typed`, when given, sees
// each sample before it is converted.
template <typename T, typename P>
Channel subscribe(transport::Participant& p, const char* topic, const std::string& qos, transport::Notifier* n,
                  std::vector<std::shared_ptr<void>>* keep,
                  std::function<void(const T&, Clock::time_point)> typed = nullptr) {
  auto reader = std::shared_ptr<transport::Reader<T>>(p.reader<T>(topic, qos, n, transport::Ordering::kAny, 1 << 17));
  keep->push_back(reader);
  Channel c;
  c.topic = topic;
  const std::string name = topic;
  c.drain = [reader, name, typed](const SampleSink& sink) {
    T sample;
    P proto;
    std::string bytes;
    Clock::time_point arrived;
    long long k = 0;
    while (reader->take(&sample, &arrived)) {
      if (typed) typed(sample, arrived);
      telemetry::toProto(sample, &proto);
      proto.SerializeToString(&bytes);
      if (sink(name, arrived, bytes)) ++k;
    }
    return k;
  };
  c.counters = [reader] { return reader->counters(); };
  c.matched_writers = [reader] { return reader->matchedWriters(); };
  return c;
}

// The metadata a log starts with: the run, the build, the configuration
// (the text of `config_file`), the mode (sil, sil-realtime, vehicle, topside).
telemetry::RunInfo runInfo(const std::string& run_id, const config::LoadedConfig& lc, const std::string& config_file,
                           const std::string& mode, const std::string& profile_name);

// This build, as runInfo records it in every log: "<version>+<commit>",
// "-dirty" for a tree with changes (services/common/version.cmake).
const char* buildVersion();

// Logger stats of these channels (a periodic or closing record of the log).
telemetry::LoggerStats channelStats(const std::vector<Channel>& channels, const char* reason);

}  // namespace holdfast::service
