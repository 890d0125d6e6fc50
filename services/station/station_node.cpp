#include "services/station/station_node.h"

#include <google/protobuf/util/json_util.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <list>
#include <mutex>
#include <random>
#include <sstream>

#include "common/config/setup.h"
#include "common/ops/setpoint.h"
#include "common/telemetry/log_writer.h"
#include "common/telemetry/schema.h"
#include "common/util/install_layout.h"
#include "common/util/json.h"
#include "services/common/link_messages.h"
#include "services/common/log_channel.h"
#include "services/common/operator_link.h"
#include "services/common/vehicle_view.h"
#include "services/station/station_api.pb.h"
#include "services/station/station_file.h"
#include "services/station/web_server.h"

namespace holdfast::station {

namespace t = transport::topic;
namespace tel = telemetry;
using service::Clock;

bool parseEndpoint(const std::string& flag, const std::string& text, std::string* address, int* port, std::string* why) {
  const size_t colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size()) {
    *why = flag + ": '" + text + "' is not ADDR:PORT (for example 127.0.0.1:8080)";
    return false;
  }
  std::string a = text.substr(0, colon);
  if (a.size() > 2 && a.front() == '[' && a.back() == ']') a = a.substr(1, a.size() - 2);
  const std::string p = text.substr(colon + 1);
  if (p.size() > 5 || p.find_first_not_of("0123456789") != std::string::npos || std::stoi(p) > 65535) {
    *why = flag + ": port '" + p + "' of '" + text + "' is not a number 0..65535";
    return false;
  }
  *address = a;
  *port = std::stoi(p);
  return true;
}

bool isLoopback(const std::string& address) { return address.rfind("127.", 0) == 0 || address == "::1" || address == "localhost"; }

namespace {

std::string randomToken() {
  std::random_device rd;  // /dev/urandom
  std::string out;
  static const char* hex = "0123456789abcdef";
  for (int i = 0; i < 24; ++i) {
    const unsigned v = rd() & 0xff;
    out += hex[v >> 4];
    out += hex[v & 15];
  }
  return out;
}

// The token of --token-file: its first line, at least 16 characters.
std::string readToken(const std::string& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw std::runtime_error("--token-file " + file + ": not a regular file");
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
  if (line.size() < 16) {
    throw std::runtime_error("--token-file " + file + ": the token (first line) has " + std::to_string(line.size()) +
                             " characters; at least 16 are needed");
  }
  for (char c : line) {
    if (c <= ' ' || c == '"' || c == '\\' || static_cast<unsigned char>(c) > 126) {
      throw std::runtime_error("--token-file " + file + ": the token may hold printable ASCII only, no spaces or quotes");
    }
  }
  return line;
}

std::string utcStamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%SZ", &tm);
  return buf;
}

// One command of the console or a CLI tool, until the vehicle answers it.
struct Pending {
  std::string name;
  std::optional<model::Vec6> eta;  // a setpoint not sent yet (no vehicle status so far)
  double timeout_s = 0.0;
  std::optional<service::CommandEcho> command;
  std::optional<service::SetpointEcho> setpoint;
  msg::Setpoint sample;
  Clock::time_point deadline, sent_at;
  ReplyFn reply;
};

struct Inbox {
  std::mutex mu;
  std::vector<std::tuple<std::string, std::string, ReplyFn>> items;  // name, body, reply
};

std::string commandReply(const service::CommandEcho& e, const std::string& name) {
  const msg::ControllerStatus& st = e.status();
  const bool refused = e.echoed() && !e.applied();
  JsonWriter j;
  j.beginObject();
  j.field("command", name).field("sent", e.sent()).field("echoed", e.echoed()).field("applied", e.applied());
  j.field("vehicle_mode", e.echoed() ? st.vehicle_mode_label().to_string() : std::string(""));
  j.field("refusal", refused ? st.refusal_code().to_string() : std::string(""));
  j.field("field", refused ? st.refusal_field().to_string() : std::string(""));
  j.field("reason", refused ? st.refusal_reason().to_string() : std::string(""));
  j.field("ack_s", e.echoed() ? std::chrono::duration<double>(Clock::now() - e.firstSentAt()).count() : std::nan(""));
  j.field("sequence", static_cast<long long>(e.lastSequence()));
  if (e.estop()) j.field("allocator_latched", e.allocatorLatched());
  j.endObject();
  return j.str();
}

std::string setpointReply(const Pending& p) {
  const service::SetpointEcho& e = *p.setpoint;
  JsonWriter j;
  j.beginObject();
  j.field("command", "setpoint").field("sequence", static_cast<long long>(p.sample.sequence_number()));
  j.field("echoed", e.echoed());
  j.key("eta_d").beginArray();
  for (double v : p.sample.eta_d()) j.value(v);
  j.endArray();
  j.field("ack_s", e.echoed() ? std::chrono::duration<double>(Clock::now() - p.sent_at).count() : std::nan(""));
  j.field("vehicle_step", e.status().step()).field("refusal", e.refusal());
  j.endObject();
  return j.str();
}

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", s);
  return buf;
}

std::string error(const std::string& what) { return JsonWriter().beginObject().field("error", what).endObject().str(); }

}  // namespace

int runStation(const StationOptions& o) {
  const std::string name = "holdfast-station";
  const config::LoadedConfig lc = service::loadConfigOrExit(name, o.common.config_file);
  const ops::OperationsSpec ops_spec = config::operations(lc.merged);
  const config::Actuators act = config::actuators(lc.merged);

  std::string console_addr, fox_addr, why;
  int console_port = 0, fox_port = 0;
  const bool foxglove = o.foxglove != "off";
  if (!parseEndpoint("--listen", o.listen, &console_addr, &console_port, &why) ||
      (foxglove && !parseEndpoint("--foxglove", o.foxglove, &fox_addr, &fox_port, &why))) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), why.c_str());
    return 2;
  }
  if ((!isLoopback(console_addr) || (foxglove && !isLoopback(fox_addr))) && o.token_file.empty()) {
    std::fprintf(stderr, "%s: --listen %s%s is not a loopback address: give --token-file (a token of at least 16 "
                 "characters that the operators share), so that a printed token is not the only key to the vehicle\n",
                 name.c_str(), o.listen.c_str(), foxglove ? (" / --foxglove " + o.foxglove).c_str() : "");
    return 2;
  }
  std::string token;
  try {
    token = o.token_file.empty() ? randomToken() : readToken(o.token_file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), e.what());
    return 2;
  }

  // The topside log.
  std::unique_ptr<tel::LogWriter> log;
  std::string log_path = o.out;
  if (log_path != "off") {
    if (log_path.empty()) {
      log_path = util::runsDirectory() + "/station-" + utcStamp() + "/topside.lcm";
    }
    try {
      std::filesystem::create_directories(std::filesystem::path(log_path).parent_path());
      log = std::make_unique<tel::LogWriter>(
          log_path, static_cast<long long>(o.max_mb * 1024 * 1024),
          service::runInfo(o.common.run_id.empty() ? "station-" + utcStamp() : o.common.run_id, lc, o.common.config_file,
                           "topside", ""));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: topside log %s: %s\n", name.c_str(), log_path.c_str(), e.what());
      return 2;
    }
  }

  auto participant = service::makeParticipant("holdfast-operator", o.common);
  transport::Notifier notifier;
  std::vector<std::shared_ptr<void>> keep;
  std::mutex view_mu;
  service::VehicleView view;
  view.link_timeout_s = ops_spec.link_timeout_s;
  std::vector<msg::ControllerStatus> fresh_statuses;  // for the commands in flight
  const auto locked = [&](auto f) {
    return [&, f](const auto& sample, Clock::time_point at) {
      std::lock_guard<std::mutex> l(view_mu);
      f(sample, at);
    };
  };
  std::vector<service::Channel> channels;
  channels.push_back(service::subscribe<msg::VehicleState, tel::VehicleState>(
      *participant, t::kVehicleStateTelemetry, "link", &notifier, &keep,
      locked([&](const msg::VehicleState& v, Clock::time_point at) { view.add(v, at); })));
  // The status topics sized for the link (issue #13), read back as the full
  // types (the fields the link does not carry are zero).
  channels.push_back(service::subscribe<msg::LinkControllerStatus, tel::LinkControllerStatus>(
      *participant, t::kControllerStatusLink, "link", &notifier, &keep,
      locked([&](const msg::LinkControllerStatus& l, Clock::time_point at) {
        const msg::ControllerStatus s = service::controllerStatusOf(l);
        view.add(s, at);
        fresh_statuses.push_back(s);
      })));
  channels.push_back(service::subscribe<msg::LinkAllocatorStatus, tel::LinkAllocatorStatus>(
      *participant, t::kAllocatorStatusLink, "link", &notifier, &keep,
      locked([&](const msg::LinkAllocatorStatus& a, Clock::time_point at) { view.add(service::allocatorStatusOf(a), at); })));
  channels.push_back(service::subscribe<msg::Event, tel::Event>(
      *participant, t::kEvent, "events", &notifier, &keep,
      locked([&](const msg::Event& e, Clock::time_point at) { view.add(e, at); })));
  channels.push_back(service::subscribe<msg::Setpoint, tel::Setpoint>(*participant, t::kSetpoint, "setpoint", &notifier, &keep));
  channels.push_back(
      service::subscribe<msg::OperatorCommand, tel::OperatorCommand>(*participant, t::kOperatorCommand, "operator", &notifier, &keep));
  auto setpoint_out = participant->writer<msg::Setpoint>(t::kSetpoint, "setpoint");
  auto command_out = participant->writer<msg::OperatorCommand>(t::kOperatorCommand, "operator");

  // Foxglove: one channel per recorded topic, in this order.
  WebOptions wo;
  wo.console_address = console_addr;
  wo.console_port = static_cast<uint16_t>(console_port);
  wo.foxglove = foxglove;
  wo.foxglove_address = fox_addr;
  wo.foxglove_port = static_cast<uint16_t>(fox_port);
  wo.token = token;
  wo.assets_dir = o.assets_dir.empty() ? service::sourcePath("services/station/web") : o.assets_dir;
  wo.schema = tel::schemaBytes();
  std::map<std::string, uint32_t> channel_ids;
  for (const auto& c : channels) {
    FoxgloveChannel fc;
    fc.id = static_cast<uint32_t>(wo.channels.size() + 1);
    fc.topic = c.topic;
    fc.schema_name = tel::channelTypes().at(c.topic);
    channel_ids[c.topic] = fc.id;
    wo.channels.push_back(fc);
  }
  const uint64_t epoch = service::bootEpoch();
  Inbox inbox;
  WebHandlers handlers;
  handlers.command = [&](const std::string& cmd, const std::string& body, ReplyFn reply) {
    {
      std::lock_guard<std::mutex> l(inbox.mu);
      inbox.items.emplace_back(cmd, body, std::move(reply));
    }
    notifier.notify();
  };
  handlers.snapshot = [&] {
    std::lock_guard<std::mutex> l(view_mu);
    return service::snapshotJson(view, Clock::now(), true);
  };
  handlers.info = [&] {
    JsonWriter j;
    j.beginObject().field("station", name).field("domain", static_cast<long long>(o.common.domain));
    j.field("identity", o.common.identity.empty() ? std::string("holdfast-operator") : o.common.identity);
    j.field("secure", !o.common.secure_dir.empty()).field("log", log ? log_path : std::string(""));
    j.field("link_timeout_s", ops_spec.link_timeout_s).field("telemetry_rate_hz", ops_spec.telemetry_rate_hz);
    // The DDS participants this station sees: over a split link, the
    // vehicle's holdfast-link only (issue #13), and the topside's own tools.
    j.key("participants").beginArray();
    for (const std::string& p : participant->discoveredParticipants()) j.value(p);
    j.endArray();
    j.key("setpoint_min_m").beginArray().value(ops_spec.setpoint_min_m.x()).value(ops_spec.setpoint_min_m.y()).value(ops_spec.setpoint_min_m.z()).endArray();
    j.key("setpoint_max_m").beginArray().value(ops_spec.setpoint_max_m.x()).value(ops_spec.setpoint_max_m.y()).value(ops_spec.setpoint_max_m.z()).endArray();
    // The console's thruster bars: names and limits (N).
    j.key("thrusters").beginArray();
    for (int i = 0; i < act.count(); ++i) {
      j.beginObject().field("name", i < static_cast<int>(act.names.size()) ? act.names[static_cast<size_t>(i)] : std::to_string(i));
      j.field("min_n", act.lower_n.size() > i ? act.lower_n(i) : -act.max_thrust_n);
      j.field("max_n", act.upper_n.size() > i ? act.upper_n(i) : act.max_thrust_n).endObject();
    }
    j.endArray();
    j.endObject();
    return j.str();
  };
  WebServer web(wo, handlers);
  try {
    web.start();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), e.what());
    return 2;
  }
  StationInfo info;
  info.pid = getpid();
  info.host = console_addr == "0.0.0.0" ? "127.0.0.1" : console_addr;
  info.port = web.consolePort();
  info.token = token;
  info.domain = o.common.domain;
  try {
    writeStationFile(info);
  } catch (const std::exception& e) {
    spdlog::warn("{}: the local tools will not find this station: {}", name, e.what());
  }
  const std::string url = "http://" + (info.host.find(':') != std::string::npos ? "[" + info.host + "]" : info.host) + ":" +
                          std::to_string(info.port) + "/";
  std::printf("holdfast station: DDS domain %d, identity %s%s\n", o.common.domain,
              o.common.identity.empty() ? "holdfast-operator" : o.common.identity.c_str(), o.common.secure_dir.empty() ? "" : " (DDS Security)");
  std::printf("holdfast station: console  %s?token=%s\n", url.c_str(), token.c_str());
  if (foxglove) std::printf("holdfast station: foxglove ws://%s:%u (Foxglove: Open connection > Foxglove WebSocket)\n", fox_addr.c_str(), web.foxglovePort());
  std::printf("holdfast station: topside log %s\n", log ? log_path.c_str() : "off");
  std::fflush(stdout);
  service::announceReady(name);

  const auto to_sinks = [&](const std::string& topic, Clock::time_point arrived, const std::string& bytes) {
    const int64_t us = service::toWallMicros(arrived);
    web.publishFoxglove(channel_ids[topic], static_cast<uint64_t>(us) * 1000u, bytes);
    return log ? log->write(topic, us, bytes) : true;
  };

  std::list<Pending> pending;
  // One counter for setpoints and commands: the vehicle keeps one last
  // sequence per source (identity, epoch) for both.
  uint64_t command_sequence = 1, heartbeat_sequence = 0;
  long long heartbeats = 0, commands = 0, setpoints = 0;
  const auto t0 = Clock::now();
  const bool heartbeat = o.heartbeat_hz > 0.0;
  const auto heartbeat_period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(heartbeat ? 1.0 / o.heartbeat_hz : 3600.0));
  auto next_heartbeat = heartbeat ? t0 : Clock::time_point::max(), next_view = t0, next_flush = t0,
       next_stats = t0 + std::chrono::seconds(1);

  // `last`: the newest status seen (a command starts from it).
  const auto accept = [&](const std::string& cmd, const std::string& body, ReplyFn reply,
                          const std::optional<msg::ControllerStatus>& last) {
    Pending p;
    p.name = cmd;
    p.reply = std::move(reply);
    google::protobuf::util::JsonParseOptions opt;
    if (cmd == "setpoint") {
      station::SetpointRequest r;
      const auto st = google::protobuf::util::JsonStringToMessage(body.empty() ? "{}" : body, &r, opt);
      if (!st.ok()) {
        p.reply({400, error("/api/setpoint: " + std::string(st.message()))});
        return;
      }
      std::optional<model::Vec6> eta;
      std::string bad;
      if (!r.text().empty()) {
        eta = ops::parseSetpoint(r.text(), ops_spec, &bad);
      } else if (r.pose_size() == 6) {
        model::Vec6 v;
        for (int i = 0; i < 6; ++i) v(i) = r.pose(i);
        if (ops::checkSetpoint(&v, ops_spec, &bad)) eta = v;
      } else {
        bad = "pose: " + std::to_string(r.pose_size()) + " numbers given; x, y, z, phi, theta, psi (6) are needed";
      }
      if (!eta) {
        p.reply({400, error("refused: " + bad)});
        return;
      }
      // Sent once the vehicle's status has been seen (as `holdfast setpoint`
      // does): its refusal count tells a refusal of this one.
      p.eta = *eta;
      const double timeout = r.timeout_s() > 0 ? std::min(r.timeout_s(), 60.0) : ops_spec.setpoint_ack_timeout_s;
      p.deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout));
      p.timeout_s = timeout;
    } else {
      station::CommandRequest r;
      const auto st = google::protobuf::util::JsonStringToMessage(body.empty() ? "{}" : body, &r, opt);
      if (!st.ok()) {
        p.reply({400, error("/api/" + cmd + ": " + std::string(st.message()))});
        return;
      }
      const ops::CommandKind kind = cmd == "arm" ? ops::CommandKind::kArm
                                    : cmd == "disarm" ? ops::CommandKind::kDisarm
                                    : cmd == "estop" ? ops::CommandKind::kEstop
                                                     : ops::CommandKind::kReset;
      p.command.emplace(kind, "station", epoch);
      if (last) p.command->observe(*last);
      p.sent_at = Clock::now();
      const double timeout = r.timeout_s() > 0 ? std::min(r.timeout_s(), 60.0) : 8.0;
      p.deadline = p.sent_at + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout));
      ++commands;
      spdlog::info("{}: {} requested", name, cmd);
    }
    pending.push_back(std::move(p));
  };

  while (!service::stopRequested() && (o.duration_s <= 0.0 || Clock::now() - t0 < std::chrono::duration<double>(o.duration_s))) {
    notifier.waitUntil(std::min({Clock::now() + std::chrono::milliseconds(20), next_heartbeat, next_view}));
    for (auto& c : channels) c.written += c.drain(to_sinks);
    std::vector<std::tuple<std::string, std::string, ReplyFn>> items;
    {
      std::lock_guard<std::mutex> l(inbox.mu);
      items.swap(inbox.items);
    }
    // One look at the view per pass: the statuses that arrived, the newest,
    // and whether the link is up. Nothing but an E-stop is written into a
    // lost link: a reliable sample would be delivered when it returns, long
    // after the operator was told it was not echoed.
    const auto now = Clock::now();
    std::vector<msg::ControllerStatus> statuses;
    std::optional<msg::ControllerStatus> last;
    std::optional<msg::AllocatorStatus> alloc;
    bool link_ok = false;
    {
      std::lock_guard<std::mutex> l(view_mu);
      statuses.swap(fresh_statuses);
      last = view.status;
      alloc = view.alloc;
      link_ok = std::string(view.link(now)) == "ok";
    }
    for (auto& [cmd, body, reply] : items) accept(cmd, body, std::move(reply), last);
    for (auto it = pending.begin(); it != pending.end();) {
      Pending& p = *it;
      bool done = false;
      if (p.command) {
        for (const auto& s : statuses) p.command->observe(s);
        if (alloc && p.command->sent()) p.command->observeAllocator(*alloc);
        // An E-stop delivered late still stops the vehicle.
        if (link_ok || p.command->estop()) {
          if (const auto c = p.command->due(now, command_out->matchedReaders() > 0, &command_sequence)) command_out->write(*c);
        }
        if (p.command->done()) {
          p.reply({p.command->applied() ? 200 : 409, commandReply(*p.command, p.name)});
          spdlog::info("{}: {} #{} {}", name, p.name, p.command->lastSequence(), p.command->applied() ? "applied" : "refused");
          done = true;
        } else if (now > p.deadline) {
          p.reply({504, commandReply(*p.command, p.name)});
          done = true;
          if (p.command->sent() && !p.command->estop()) {
            command_out.reset();  // withdrawn: see the setpoint's
            command_out = participant->writer<msg::OperatorCommand>(t::kOperatorCommand, "operator");
            spdlog::warn("{}: {} not echoed; withdrawn", name, p.name);
          }
        }
      } else if (!p.setpoint) {
        if (last && link_ok) {
          p.sample = service::makeSetpoint(*p.eta, "station", epoch, static_cast<uint32_t>(command_sequence++), last);
          if (!setpoint_out->write(p.sample)) {
            p.reply({500, error("writing " + std::string(t::kSetpoint) + " failed")});
            done = true;
          } else {
            ++setpoints;
            p.sent_at = now;
            p.setpoint.emplace(p.sample, last);
            spdlog::info("{}: setpoint #{} sent", name, p.sample.sequence_number());
          }
        } else if (now > p.deadline) {
          p.reply({503, error(last ? "the link is lost (nothing from the vehicle for over " + seconds(ops_spec.link_timeout_s) +
                                         " s); nothing sent"
                                   : "no status from the vehicle on " + std::string(t::kControllerStatusLink) + " within " +
                                         seconds(p.timeout_s) + " s (link down, wrong domain " +
                                         std::to_string(o.common.domain) + ", or refused credentials); nothing sent")});
          done = true;
        }
      } else {
        for (const auto& s : statuses) p.setpoint->observe(s);
        if (p.setpoint->echoed() || p.setpoint->refused() || now > p.deadline) {
          p.reply({p.setpoint->echoed() ? 200 : p.setpoint->refused() ? 409 : 504, setpointReply(p)});
          done = true;
          if (!p.setpoint->echoed() && !p.setpoint->refused()) {
            // Not echoed: a new writer, so that the old one's history cannot
            // deliver this setpoint later (a CLI tool's writer ends with it).
            setpoint_out.reset();
            setpoint_out = participant->writer<msg::Setpoint>(t::kSetpoint, "setpoint");
            spdlog::warn("{}: setpoint #{} not echoed; withdrawn", name, p.sample.sequence_number());
          }
        }
      }
      it = done ? pending.erase(it) : std::next(it);
    }
    if (heartbeat && now >= next_heartbeat) {
      command_out->write(service::makeHeartbeat("station-heartbeat", epoch, ++heartbeat_sequence));
      ++heartbeats;
      next_heartbeat += heartbeat_period;
      if (next_heartbeat < now) next_heartbeat = now + heartbeat_period;
    }
    if (now >= next_view) {
      web.broadcastConsole(handlers.snapshot());
      next_view = now + std::chrono::milliseconds(100);
    }
    if (log && now >= next_flush) {
      if (!log->flush() && log->failures() == 1) spdlog::error("{}: {}; events are being lost", name, log->error());
      next_flush = now + std::chrono::milliseconds(100);
    }
    if (log && now >= next_stats) {
      log->writeStats(service::channelStats(channels, "periodic"), tel::nowMicros());
      next_stats = now + std::chrono::seconds(1);
    }
  }
  for (auto& p : pending) p.reply({503, error("the station is stopping")});
  for (auto& c : channels) c.written += c.drain(to_sinks);
  web.stop();
  removeStationFile(o.common.domain, info.pid);
  long long written = 0, dropped = 0;
  if (log) {
    const tel::LoggerStats s = service::channelStats(channels, "close");
    log->writeStats(s, tel::nowMicros());
    if (!log->close()) spdlog::error("{}: {} ({} failed writes): the log is incomplete", name, log->error(), log->failures());
    written = s.written();
    dropped = s.dropped();
  }
  const WebCounters wc = web.counters();
  JsonWriter j;
  j.beginObject().field("log", log ? log_path : std::string("")).field("messages", written).field("dropped", dropped);
  j.field("heartbeats", heartbeats).field("commands", commands).field("setpoints", setpoints);
  j.field("http_requests", wc.http_requests).field("forbidden", wc.forbidden);
  j.field("console_clients", wc.console_clients).field("console_frames", wc.console_frames);
  j.field("foxglove_clients", wc.foxglove_clients).field("foxglove_frames", wc.foxglove_frames).field("foxglove_dropped", wc.foxglove_dropped);
  j.endObject();
  service::announceStats(name, j.str(), *participant);
  return 0;
}

}  // namespace holdfast::station
