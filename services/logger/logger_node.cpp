#include "services/logger/logger_node.h"

#include <spdlog/spdlog.h>

#include "common/util/json.h"
#include "services/common/messages.h"

namespace holdfast::service {

namespace {

struct Channel {
  std::string topic;
  std::function<long long()> drain;  // takes everything queued, returns how many
  std::function<transport::ReaderCounters()> counters;
  long long taken = 0;
};

template <typename T>
Channel subscribe(transport::Participant& p, const char* topic, const std::string& qos, transport::Notifier* n,
                  std::vector<std::shared_ptr<void>>* keep) {
  auto reader = std::shared_ptr<transport::Reader<T>>(p.reader<T>(topic, qos, n, transport::Ordering::kAny, 1 << 16));
  keep->push_back(reader);
  Channel c;
  c.topic = topic;
  c.drain = [reader] {
    T sample;
    long long k = 0;
    while (reader->take(&sample)) ++k;
    return k;
  };
  c.counters = [reader] { return reader->counters(); };
  return c;
}

}  // namespace

int runLogger(const LoggerNodeOptions& o) {
  const std::string name = "holdfast-logger";
  loadConfigOrExit(name, o.common.config_file);
  auto participant = makeParticipant(name, o.common);
  transport::Notifier notifier;
  std::vector<std::shared_ptr<void>> keep;
  const std::string qos = loggerProfile(o.common);
  std::vector<Channel> channels;
  channels.push_back(subscribe<msg::VehicleState>(*participant, transport::topic::kVehicleState, qos, &notifier, &keep));
  channels.push_back(subscribe<msg::Disturbance>(*participant, transport::topic::kDisturbance, qos, &notifier, &keep));
  channels.push_back(subscribe<msg::Setpoint>(*participant, transport::topic::kSetpoint, "setpoint", &notifier, &keep));
  channels.push_back(subscribe<msg::ThrustCommand>(*participant, transport::topic::kThrustCommand, qos, &notifier, &keep));
  channels.push_back(subscribe<msg::ActuatorCommand>(*participant, transport::topic::kActuatorCommand, qos, &notifier, &keep));
  channels.push_back(subscribe<msg::ControllerStatus>(*participant, transport::topic::kControllerStatus, "logger", &notifier, &keep));
  channels.push_back(subscribe<msg::AllocatorStatus>(*participant, transport::topic::kAllocatorStatus, "logger", &notifier, &keep));
  announceReady(name);
  while (!stopRequested()) {
    notifier.waitUntil(Clock::now() + std::chrono::milliseconds(100));
    for (auto& c : channels) c.taken += c.drain();
  }
  for (auto& c : channels) c.taken += c.drain();
  JsonWriter j;
  j.beginObject();
  long long total = 0, dropped = 0, lost = 0;
  j.key("topics").beginObject();
  for (auto& c : channels) {
    const auto k = c.counters();
    total += c.taken;
    dropped += k.dropped();
    lost += k.lost;
    j.key(c.topic).raw(countersJson(k));
  }
  j.endObject();
  j.field("messages", total).field("dropped", dropped).field("lost", lost);
  j.endObject();
  announceStats(name, j.str());
  return 0;
}

}  // namespace holdfast::service
