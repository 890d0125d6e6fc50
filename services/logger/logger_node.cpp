#include "services/logger/logger_node.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "common/config/setup.h"
#include "common/telemetry/log_writer.h"
#include "common/telemetry/schema.h"
#include "common/util/json.h"
#include "idl/telemetry_convert.h"
#include "services/common/link_messages.h"
#include "services/common/log_channel.h"
#include "services/common/messages.h"
#include "services/common/nav_messages.h"

namespace holdfast::service {

namespace {

}  // namespace

int runLogger(const LoggerNodeOptions& o) {
  const std::string name = "holdfast-logger";
  const config::LoadedConfig lc = loadConfigOrExit(name, o.common.config_file);

  const telemetry::RunInfo run =
      runInfo(o.common.run_id, lc, o.common.config_file, o.mode.empty() ? (o.common.realtime ? "sil-realtime" : "sil") : o.mode,
              o.profile_name);

  std::unique_ptr<telemetry::LogWriter> writer;
  try {
    std::filesystem::create_directories(std::filesystem::path(o.out).parent_path());
    writer = std::make_unique<telemetry::LogWriter>(o.out, static_cast<long long>(o.max_mb * 1024 * 1024), run);
  } catch (const std::exception& e) {
    spdlog::error("{}: {}", name, e.what());
    return 2;
  }

  auto participant = makeParticipant(name, o.common);
  transport::Notifier notifier;
  std::vector<std::shared_ptr<void>> keep;
  const std::string qos = loggerProfile(o.common);
  namespace t = transport::topic;
  namespace tel = telemetry;
  std::vector<Channel> channels;
  if (o.topics == "link") {
    // Topside: what crosses the link, with the link's QoS (deploy/dds/qos.xml).
    channels.push_back(subscribe<msg::VehicleState, tel::VehicleState>(*participant, t::kVehicleStateTelemetry, "link", &notifier, &keep));
    channels.push_back(subscribe<msg::Setpoint, tel::Setpoint>(*participant, t::kSetpoint, "setpoint", &notifier, &keep));
    channels.push_back(subscribe<msg::LinkControllerStatus, tel::LinkControllerStatus>(*participant, t::kControllerStatusLink, "link", &notifier, &keep));
    channels.push_back(subscribe<msg::LinkAllocatorStatus, tel::LinkAllocatorStatus>(*participant, t::kAllocatorStatusLink, "link", &notifier, &keep));
    channels.push_back(subscribe<msg::OperatorCommand, tel::OperatorCommand>(*participant, t::kOperatorCommand, "operator", &notifier, &keep));
    channels.push_back(subscribe<msg::Event, tel::Event>(*participant, t::kEvent, "events", &notifier, &keep));
  } else {
    channels.push_back(subscribe<msg::VehicleState, tel::VehicleState>(*participant, t::kVehicleState, qos, &notifier, &keep));
    // Best effort whatever the mode: the telemetry writer is (qos.xml).
    channels.push_back(subscribe<msg::VehicleState, tel::VehicleState>(*participant, t::kVehicleStateTelemetry, "link", &notifier, &keep));
    channels.push_back(subscribe<msg::Disturbance, tel::Disturbance>(*participant, t::kDisturbance, qos, &notifier, &keep));
    channels.push_back(subscribe<msg::Setpoint, tel::Setpoint>(*participant, t::kSetpoint, "setpoint", &notifier, &keep));
    channels.push_back(subscribe<msg::ThrustCommand, tel::ThrustCommand>(*participant, t::kThrustCommand, qos, &notifier, &keep));
    channels.push_back(subscribe<msg::ActuatorCommand, tel::ActuatorCommand>(*participant, t::kActuatorCommand, qos, &notifier, &keep));
    const std::string status_qos = loggerStatusProfile(o.common);
    channels.push_back(subscribe<msg::ControllerStatus, tel::ControllerStatus>(*participant, t::kControllerStatus, status_qos, &notifier, &keep));
    channels.push_back(subscribe<msg::AllocatorStatus, tel::AllocatorStatus>(*participant, t::kAllocatorStatus, status_qos, &notifier, &keep));
    // Issue #11: the sensors, the sync marker and the estimate.
    channels.push_back(subscribe<msg::NavigationState, tel::NavigationState>(*participant, t::kNavigationState, qos, &notifier, &keep));
    channels.push_back(subscribe<msg::Imu, tel::Imu>(*participant, t::kImu, qos, &notifier, &keep));
    channels.push_back(subscribe<msg::Attitude, tel::Attitude>(*participant, t::kAttitude, qos, &notifier, &keep));
    channels.push_back(subscribe<msg::Depth, tel::Depth>(*participant, t::kDepth, qos, &notifier, &keep));
    channels.push_back(subscribe<msg::Dvl, tel::Dvl>(*participant, t::kDvl, qos, &notifier, &keep));
    channels.push_back(subscribe<msg::PositionFix, tel::PositionFix>(*participant, t::kPositionFix, qos, &notifier, &keep));
    channels.push_back(subscribe<msg::SensorSync, tel::SensorSync>(*participant, t::kSensorSync, qos, &notifier, &keep));
    // Issue #12: operator commands (volatile: a transient-local reader would
    // not match), events, and the vehicle's health.
    channels.push_back(subscribe<msg::OperatorCommand, tel::OperatorCommand>(*participant, t::kOperatorCommand, "operator", &notifier, &keep));
    channels.push_back(subscribe<msg::Event, tel::Event>(*participant, t::kEvent, "logger", &notifier, &keep));
    channels.push_back(subscribe<msg::VehicleHealth, tel::VehicleHealth>(*participant, t::kVehicleHealth, qos, &notifier, &keep));
    // Issue #13: what the vehicle sends the topside, as it sent it.
    channels.push_back(subscribe<msg::LinkControllerStatus, tel::LinkControllerStatus>(*participant, t::kControllerStatusLink, "link", &notifier, &keep));
    channels.push_back(subscribe<msg::LinkAllocatorStatus, tel::LinkAllocatorStatus>(*participant, t::kAllocatorStatusLink, "link", &notifier, &keep));
  }
  // sil: READY only once every topic the run publishes has matched, so
  // that the plant's first step is in the log for every topic (the start
  // gate waits for READY; without this the logger sometimes matched the
  // disturbance writer 0.8 s late, past its then 64-sample history, and replay
  // found a gap). At sea services come and go: no waiting.
  if (!o.wait_writers.empty()) {
    std::vector<const Channel*> wanted;
    for (const std::string& topic : o.wait_writers) {
      const Channel* found = nullptr;
      for (const auto& ch : channels) {
        if (ch.topic == topic) found = &ch;
      }
      if (found == nullptr) {
        std::fprintf(stderr, "%s: --wait-writers: %s is not a topic this logger records\n", name.c_str(), topic.c_str());
        return 2;
      }
      wanted.push_back(found);
    }
    if (!waitFor(notifier, o.common.ready_timeout_s, [&] {
          return std::all_of(wanted.begin(), wanted.end(), [](const Channel* ch) { return ch->matched_writers() >= 1; });
        })) {
      for (const Channel* ch : wanted) {
        if (ch->matched_writers() < 1) spdlog::error("{}: no writer of {} matched within {} s", name, ch->topic, o.common.ready_timeout_s);
      }
      return stopRequested() ? 0 : 1;
    }
  }
  // The loop below drains every 20 ms (and before each flush): a wake per
  // sample cost the lockstep run about a tenth of its speed (issue #14).
  notifier.setDataWakeups(false);
  std::printf("LOG %s\n", o.out.c_str());
  std::fflush(stdout);
  announceReady(name);

  const auto stats = [&](const char* reason) {
    const telemetry::LoggerStats s = channelStats(channels, reason);
    writer->writeStats(s, telemetry::nowMicros());
    return std::make_pair(static_cast<long long>(s.written()), static_cast<long long>(s.dropped()));
  };
  const SampleSink to_log = [&](const std::string& topic, Clock::time_point arrived, const std::string& bytes) {
    return writer->write(topic, toWallMicros(arrived), bytes);
  };

  const auto flush_every = std::chrono::milliseconds(o.flush_ms);
  auto last_flush = Clock::now(), last_stats = Clock::now();
  while (!stopRequested()) {
    notifier.waitUntil(std::min(Clock::now() + std::chrono::milliseconds(20), last_flush + flush_every));
    for (auto& c : channels) c.written += c.drain(to_log);
    const auto now = Clock::now();
    if (now - last_stats >= std::chrono::seconds(1)) {
      stats("periodic");
      last_stats = now;
    }
    if (now - last_flush >= flush_every) {
      // At most flush_ms of data can be lost to a crash. A failed flush
      // (disk full) is said at once, and makes the logger exit 1.
      if (!writer->flush() && writer->failures() == 1) spdlog::error("{}: {}; events are being lost", name, writer->error());
      last_flush = now;
    }
  }
  for (auto& c : channels) c.written += c.drain(to_log);
  const auto [written, dropped] = stats("close");
  const bool whole = writer->close();
  if (!whole) spdlog::error("{}: {} ({} failed writes): the log is incomplete", name, writer->error(), writer->failures());

  JsonWriter j;
  j.beginObject();
  j.field("log", o.out).field("files", static_cast<long long>(writer->files().size()));
  j.field("messages", written).field("dropped", dropped);
  j.key("topics").beginObject();
  for (const auto& c : channels) j.key(c.topic).raw(countersJson(c.counters()));
  j.endObject();
  j.endObject();
  announceStats(name, j.str(), *participant);
  return whole ? 0 : 1;
}

}  // namespace holdfast::service
