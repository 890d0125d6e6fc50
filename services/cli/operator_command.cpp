// The topside operator's tools (deploy/README.md):
//   holdfast setpoint x,y,z,phi,theta,psi   validated, then sent; waits until
//                                           the vehicle's status echoes it
//   holdfast monitor [--once] [--json]      live view of the vehicle's status
//   holdfast arm | disarm | estop | reset   an operator command (issue #12);
//                                           waits for the vehicle's echo
// Both are DDS participants like the services, with the same --domain,
// --dds-profile, --secure, --identity, --peer and --interface flags.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <optional>
#include <thread>

#include "common/config/loader.h"
#include "common/config/setup.h"
#include "common/model/dynamics.h"
#include "common/util/json.h"
#include "services/cli/commands.h"
#include "services/cli/run_common.h"
#include "services/common/link_messages.h"
#include "services/common/messages.h"
#include "services/common/operator_link.h"
#include "services/common/vehicle_view.h"
#include "services/station/station_client.h"
#include "services/station/station_file.h"
#include "services/common/service.h"

namespace holdfast::cli {

namespace {

using Clock = std::chrono::steady_clock;
namespace t = transport::topic;

std::atomic<bool> g_stop{false};
extern "C" void onStopSignal(int) { g_stop = true; }

struct OperatorFlags {
  std::string config_file;
  service::DdsOptions dds;
  bool no_station = false;
};

void addOperatorFlags(CLI::App* app, OperatorFlags* f) {
  app->add_option("--config", f->config_file, "Configuration (operations {} limits; default deploy/config/sasuv6.pbtxt)");
  service::addDdsOptions(app, &f->dds);
  app->add_flag("--no-station", f->no_station, "Talk DDS directly even when a station (holdfast station) runs for this domain");
}

// ------------------------------------------------------------ via the station

// The station running for this domain (issue #13), unless --no-station, or a
// test flag (--sequence, --epoch) asks for this tool's own DDS source.
std::optional<station::StationInfo> stationFor(const OperatorFlags& f, bool direct) {
  if (f.no_station || direct) return std::nullopt;
  return station::findStation(f.dds.domain);
}

using station::jsonField;

// The station's answer as this tool's own: stdout (--json), a message, the
// exit status (0 applied, 1 not echoed or no vehicle, 2 refused).
int stationOutcome(const std::string& tool, const station::StationInfo& s, const station::HttpResult& r, bool json) {
  if (json && r.status != 403) std::cout << r.body << (r.body.empty() || r.body.back() != '\n' ? "\n" : "");
  const std::string via = "through the station (pid " + std::to_string(s.pid) + ", http://" + s.host + ":" + std::to_string(s.port) + ")";
  const std::string ack = jsonField(r.body, "ack_s");
  const std::string ms = ack.empty() ? "?" : std::to_string(static_cast<long long>(std::atof(ack.c_str()) * 1e3 + 0.5));
  switch (r.status) {
    case 200:
      if (tool == "setpoint") {
        std::fprintf(stderr, "holdfast setpoint: #%s in use on the vehicle, echoed %s ms after sending, %s\n",
                     jsonField(r.body, "sequence").c_str(), ms.c_str(), via.c_str());
      } else {
        std::fprintf(stderr, "holdfast %s: applied; the vehicle is %s (echoed %s ms after sending, %s)\n", tool.c_str(),
                     jsonField(r.body, "vehicle_mode").c_str(), ms.c_str(), via.c_str());
      }
      return 0;
    case 409:
      if (tool == "setpoint") {
        std::fprintf(stderr, "holdfast setpoint: the vehicle refused setpoint #%s: %s\n", jsonField(r.body, "sequence").c_str(),
                     jsonField(r.body, "refusal").c_str());
      } else {
        std::fprintf(stderr, "holdfast %s: refused: %s (%s): %s; the vehicle is %s\n", tool.c_str(),
                     jsonField(r.body, "refusal").c_str(), jsonField(r.body, "field").c_str(),
                     jsonField(r.body, "reason").c_str(), jsonField(r.body, "vehicle_mode").c_str());
      }
      return 2;
    case 400:
      std::fprintf(stderr, "holdfast %s: %s\n", tool.c_str(), jsonField(r.body, "error").c_str());
      return 2;
    case 403:
      std::fprintf(stderr, "holdfast %s: the station refused the token of %s (a station restarted with a new one?); "
                   "try --no-station\n", tool.c_str(), station::stationFile(s.domain).c_str());
      return 2;
    case 504:
      if (jsonField(r.body, "echoed") == "true" && jsonField(r.body, "allocator_latched") == "false") {
        std::fprintf(stderr, "holdfast %s: the controller is %s, but the allocator did not report its own latch in time, "
                     "%s: send it again, or cut the thrusters' power\n", tool.c_str(),
                     jsonField(r.body, "vehicle_mode").c_str(), via.c_str());
        return 1;
      }
      std::fprintf(stderr, "holdfast %s: the vehicle did not echo it in time (link lost?), %s\n", tool.c_str(), via.c_str());
      return 1;
    default:
      std::fprintf(stderr, "holdfast %s: the station answered HTTP %d: %s\n", tool.c_str(), r.status,
                   jsonField(r.body, "error").c_str());
      return 1;
  }
}

// Sends it through the station; nullopt when the station did not answer
// (then the tool goes over DDS itself).
std::optional<int> viaStation(const std::string& tool, const OperatorFlags& f, bool direct, const std::string& body,
                              double timeout_s, bool json) {
  const auto s = stationFor(f, direct);
  if (!s) return std::nullopt;
  const station::HttpResult r = station::httpRequest(s->host, s->port, "POST", "/api/" + tool, s->token, body, timeout_s + 5.0);
  if (r.status == 0) {
    std::fprintf(stderr, "holdfast %s: the station (pid %lld, %s:%d) did not answer (%s); sending over DDS\n", tool.c_str(),
                 s->pid, s->host.c_str(), s->port, r.error.c_str());
    return std::nullopt;
  }
  return stationOutcome(tool, *s, r, json);
}

// The configuration's operations {}, or a message and exit status 2.
std::optional<ops::OperationsSpec> loadOperations(const std::string& tool, const std::string& file) {
  try {
    const config::LoadedConfig lc =
        config::loadConfig(file.empty() ? sourcePath("deploy/config/sasuv6.pbtxt") : file);
    return config::operations(lc.merged);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "holdfast %s: %s\n", tool.c_str(), e.what());
    return std::nullopt;
  }
}

std::unique_ptr<transport::Participant> participantFor(const std::string& tool, const OperatorFlags& f,
                                                       const std::string& default_identity) {
  transport::ParticipantOptions p = service::participantOptions(default_identity, f.dds);
  p.log_warnings = false;
  try {
    return std::make_unique<transport::Participant>(p);
  } catch (const transport::TransportError& e) {
    std::fprintf(stderr, "holdfast %s: %s\n", tool.c_str(), e.what());
    return nullptr;
  }
}

void installStop() {
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

// The next status from the link topics (issue #13), as the full type.
bool takeStatus(transport::Reader<msg::LinkControllerStatus>& r, msg::ControllerStatus* out,
                Clock::time_point* at = nullptr) {
  msg::LinkControllerStatus l;
  if (!r.take(&l, at)) return false;
  *out = service::controllerStatusOf(l);
  return true;
}

bool takeStatus(transport::Reader<msg::LinkAllocatorStatus>& r, msg::AllocatorStatus* out, Clock::time_point* at = nullptr) {
  msg::LinkAllocatorStatus l;
  if (!r.take(&l, at)) return false;
  *out = service::allocatorStatusOf(l);
  return true;
}

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// ------------------------------------------------------------------ setpoint

struct SetpointFlags {
  OperatorFlags op;
  std::string pose;
  double timeout_s = -1.0;  // < 0: operations.setpoint_ack_timeout_s
  double linger_s = 1.0;    // after the echo, for late-matching topside readers
  long long sequence = 0;   // > 0: this sequence number, sent without waiting for a status
  unsigned long long epoch = 0;  // > 0: this boot epoch (tests: resend an old command); 0: now
  bool json = false;
};

int runSetpoint(const SetpointFlags& f) {
  const auto ops_spec = loadOperations("setpoint", f.op.config_file);
  if (!ops_spec) return 2;
  std::string why;
  const std::optional<model::Vec6> eta = ops::parseSetpoint(f.pose, *ops_spec, &why);
  if (!eta) {
    std::fprintf(stderr, "holdfast setpoint: refused: %s\n", why.c_str());
    return 2;
  }
  const double timeout = f.timeout_s >= 0.0 ? f.timeout_s : ops_spec->setpoint_ack_timeout_s;
  {
    JsonWriter body;
    body.beginObject().key("pose").beginArray();
    for (int i = 0; i < 6; ++i) body.value((*eta)(i));
    body.endArray().field("timeout_s", std::max(timeout, 0.001)).endObject();
    if (const auto rc = viaStation("setpoint", f.op, f.sequence > 0 || f.epoch > 0, body.str(), timeout, f.json)) return *rc;
  }
  installStop();
  auto participant = participantFor("setpoint", f.op, "holdfast-operator");
  if (!participant) return 2;
  transport::Notifier notifier;
  std::unique_ptr<transport::Writer<msg::Setpoint>> writer;
  std::unique_ptr<transport::Reader<msg::LinkControllerStatus>> status_in;
  try {
    writer = participant->writer<msg::Setpoint>(t::kSetpoint, "setpoint");
    status_in = participant->reader<msg::LinkControllerStatus>(t::kControllerStatusLink, "link", &notifier, transport::Ordering::kAny);
  } catch (const transport::TransportError& e) {
    std::fprintf(stderr, "holdfast setpoint: %s\n", e.what());
    return 2;
  }
  const auto t0 = Clock::now();
  const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout));
  // The vehicle's current setpoint sequence, so that ours is newer, and its
  // refusal count, so that a refusal of ours can be told. With --sequence
  // the status is waited for 3 s at most, then the setpoint is sent anyway
  // (a tool without permission to read the status still publishes). The
  // link status comes at 2 Hz, after discovery: 1 s was too short under
  // load, and without it a repeat cannot be told from its echo.
  msg::ControllerStatus st;
  bool have_status = false;
  const auto status_deadline = f.sequence > 0 ? std::min(deadline, t0 + std::chrono::seconds(3)) : deadline;
  while (!have_status && !g_stop && Clock::now() < status_deadline) {
    notifier.waitUntil(std::min(status_deadline, Clock::now() + std::chrono::milliseconds(50)));
    while (takeStatus(*status_in, &st)) have_status = true;
  }
  if (!have_status && f.sequence == 0) {
    std::fprintf(stderr, "holdfast setpoint: no status from the vehicle on %s within %.1f s (link down, wrong domain %d, "
                 "or refused credentials); nothing sent\n", t::kControllerStatusLink, timeout, f.op.dds.domain);
    return 1;
  }
  const std::optional<msg::ControllerStatus> before = have_status ? std::optional<msg::ControllerStatus>(st) : std::nullopt;
  const msg::Setpoint sp = service::makeSetpoint(
      *eta, "operator", f.epoch > 0 ? f.epoch : service::bootEpoch(),
      f.sequence > 0 ? static_cast<uint32_t>(f.sequence) : st.setpoint_sequence() + 1, before);
  const auto sent = Clock::now();
  if (!writer->write(sp)) {
    std::fprintf(stderr, "holdfast setpoint: writing %s failed\n", t::kSetpoint);
    return 1;
  }
  service::SetpointEcho echo(sp, before);
  while (!echo.echoed() && !echo.refused() && !g_stop && Clock::now() < deadline) {
    notifier.waitUntil(std::min(deadline, Clock::now() + std::chrono::milliseconds(50)));
    while (takeStatus(*status_in, &st)) echo.observe(st);
  }
  const bool echoed = echo.echoed(), refused = echo.refused();
  const std::string& refusal = echo.refusal();
  const double rtt = since(sent);
  if (echoed) {
    // Readers that match a moment later (a topside logger discovering this
    // new participant) still get it from the transient-local history while
    // the writer lives: linger, then let every matched reader acknowledge.
    const auto linger_until = Clock::now() + std::chrono::milliseconds(static_cast<int>(f.linger_s * 1e3));
    while (!g_stop && Clock::now() < linger_until) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    writer->waitForAcknowledgments(1.0);
  }
  if (f.json) {
    JsonWriter j;
    j.beginObject();
    j.field("sequence", static_cast<long long>(sp.sequence_number())).field("echoed", echoed);
    j.key("eta_d").beginArray();
    for (int i = 0; i < 6; ++i) j.value((*eta)(i));
    j.endArray();
    j.field("ack_s", echoed ? rtt : std::nan("")).field("vehicle_step", st.step());
    j.endObject();
    std::cout << j.str() << "\n";
  }
  if (refused) {
    std::fprintf(stderr, "holdfast setpoint: the vehicle refused setpoint #%u: %s\n", sp.sequence_number(), refusal.c_str());
    return 2;
  }
  if (!echoed) {
    std::fprintf(stderr, "holdfast setpoint: the vehicle did not echo setpoint #%u within %.1f s (link lost, or the "
                 "vehicle refused it: see its controller log)\n", sp.sequence_number(), timeout);
    return 1;
  }
  std::fprintf(stderr, "holdfast setpoint: #%u (%.3f, %.3f, %.3f m; %.3f, %.3f, %.3f rad) in use on the vehicle, "
               "echoed %.0f ms after sending%s\n", sp.sequence_number(), (*eta)(0), (*eta)(1), (*eta)(2), (*eta)(3),
               (*eta)(4), (*eta)(5), rtt * 1e3,
               before ? "" : " (no vehicle status was seen before sending: a repeat of the setpoint already in use "
                             "cannot be told from its echo)");
  return 0;
}

// ------------------------------------------------------- arm, disarm, estop, reset

struct ModeCommandFlags {
  OperatorFlags op;
  ops::CommandKind kind = ops::CommandKind::kArm;
  double timeout_s = 8.0;
  long long sequence = 0;
  unsigned long long epoch = 0;
  bool json = false;
};

int runModeCommand(const ModeCommandFlags& f) {
  const std::string tool = ops::commandName(f.kind);
  const std::string body = JsonWriter().beginObject().field("timeout_s", std::max(f.timeout_s, 0.001)).endObject().str();
  if (const auto rc = viaStation(tool, f.op, f.sequence > 0 || f.epoch > 0, body, f.timeout_s, f.json)) return *rc;
  installStop();
  auto participant = participantFor(tool, f.op, "holdfast-operator");
  if (!participant) return 2;
  transport::Notifier notifier;
  std::unique_ptr<transport::Writer<msg::OperatorCommand>> writer;
  std::unique_ptr<transport::Reader<msg::LinkControllerStatus>> status_in;
  std::unique_ptr<transport::Reader<msg::LinkAllocatorStatus>> alloc_in;  // an E-stop's second latch
  try {
    writer = participant->writer<msg::OperatorCommand>(t::kOperatorCommand, "operator");
    status_in = participant->reader<msg::LinkControllerStatus>(t::kControllerStatusLink, "link", &notifier, transport::Ordering::kAny);
    if (f.kind == ops::CommandKind::kEstop) {
      alloc_in = participant->reader<msg::LinkAllocatorStatus>(t::kAllocatorStatusLink, "link", &notifier, transport::Ordering::kAny);
    }
  } catch (const transport::TransportError& e) {
    std::fprintf(stderr, "holdfast %s: %s\n", tool.c_str(), e.what());
    return 2;
  }
  const auto t0 = Clock::now();
  const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(f.timeout_s));
  service::CommandEcho echo(f.kind, "operator", f.epoch > 0 ? f.epoch : service::bootEpoch());
  uint64_t sequence = f.sequence > 0 ? static_cast<uint64_t>(f.sequence) : 1;
  msg::ControllerStatus st;
  msg::AllocatorStatus as;
  Clock::time_point echoed_at{};  // the controller's echo (an E-stop may wait longer for the allocator's)
  while (!echo.done() && !g_stop && Clock::now() < deadline) {
    if (const auto c = echo.due(Clock::now(), writer->matchedReaders() > 0, &sequence)) {
      if (!writer->write(*c)) {
        std::fprintf(stderr, "holdfast %s: writing %s failed\n", tool.c_str(), t::kOperatorCommand);
        return 1;
      }
    }
    notifier.waitUntil(std::min(deadline, Clock::now() + std::chrono::milliseconds(20)));
    while (takeStatus(*status_in, &st)) echo.observe(st);
    while (alloc_in && takeStatus(*alloc_in, &as)) echo.observeAllocator(as);
    if (echo.echoed() && echoed_at == Clock::time_point{}) echoed_at = Clock::now();
  }
  // Every matched reader has the last one before this participant goes.
  if (echo.sent()) writer->waitForAcknowledgments(1.0);
  const bool sent = echo.sent(), echoed = echo.echoed(), applied = echo.applied();
  const bool unlatched = echo.estop() && echoed && applied && !echo.allocatorLatched();
  const Clock::time_point sent_at = echo.firstSentAt();
  st = echo.status();
  const double rtt = std::chrono::duration<double>((echoed_at == Clock::time_point{} ? Clock::now() : echoed_at) - sent_at).count();
  const std::string mode = st.vehicle_mode_label().to_string();
  if (f.json) {
    JsonWriter j;
    j.beginObject();
    j.field("command", tool).field("sent", sent).field("echoed", echoed).field("applied", applied);
    j.field("vehicle_mode", echoed ? mode : std::string(""));
    j.field("refusal", echoed && !applied ? st.refusal_code().to_string() : std::string(""));
    j.field("field", echoed && !applied ? st.refusal_field().to_string() : std::string(""));
    j.field("reason", echoed && !applied ? st.refusal_reason().to_string() : std::string(""));
    j.field("ack_s", echoed ? rtt : std::nan(""));
    if (echo.estop()) j.field("allocator_latched", echo.allocatorLatched());
    j.endObject();
    std::cout << j.str() << "\n";
  }
  if (!sent) {
    std::fprintf(stderr, "holdfast %s: no vehicle matched %s within %.1f s (link down, wrong domain %d, or refused "
                 "credentials); nothing sent\n", tool.c_str(), t::kOperatorCommand, f.timeout_s, f.op.dds.domain);
    return 1;
  }
  if (!echoed) {
    std::fprintf(stderr, "holdfast %s: the vehicle did not echo the command within %.1f s (link lost?)\n", tool.c_str(),
                 f.timeout_s);
    return 1;
  }
  if (unlatched) {
    std::fprintf(stderr, "holdfast %s: the controller is %s (echoed %.0f ms after sending), but the allocator did not "
                 "report its own latch on %s within %.1f s: send it again, or cut the thrusters' power\n", tool.c_str(),
                 mode.c_str(), rtt * 1e3, t::kAllocatorStatusLink, f.timeout_s);
    return 1;
  }
  if (!applied) {
    std::fprintf(stderr, "holdfast %s: refused: %s (%s): %s; the vehicle is %s\n", tool.c_str(),
                 st.refusal_code().to_string().c_str(), st.refusal_field().to_string().c_str(),
                 st.refusal_reason().to_string().c_str(), mode.c_str());
    return 2;
  }
  std::fprintf(stderr, "holdfast %s: applied; the vehicle is %s (echoed %.0f ms after sending%s)\n", tool.c_str(), mode.c_str(),
               rtt * 1e3, echo.estop() ? "; the allocator latched it too" : "");
  return 0;
}

// ------------------------------------------------------------------- monitor

struct MonitorFlags {
  OperatorFlags op;
  bool once = false;
  bool json = false;
  double interval_s = 0.5;
  double wait_s = 5.0;       // --once: how long to wait for the vehicle
  double duration_s = 0.0;   // 0: until Ctrl-C
  bool heartbeat = false;    // also send the operator heartbeat (1 Hz), as holdfast-operator
};

using service::VehicleView;
using service::lawName;
using service::statusName;

std::string snapshotText(const VehicleView& m) {
  char buf[512];
  std::string out = "Holdfast monitor\n";
  const double age = m.linkAge(Clock::now());
  const char* link = !m.last_rx ? "NO DATA" : (age > m.link_timeout_s ? "LOST" : "ok");
  std::snprintf(buf, sizeof buf, "  link       %-8s age %6.2f s   outages %lld (longest %.1f s)\n", link, age, m.outages,
                m.longest_gap_s);
  out += buf;
  if (m.status) {
    const auto& s = *m.status;
    std::snprintf(buf, sizeof buf, "  vehicle    t = %.2f s (step %lld)   law %s   status %s\n", s.sim_time_s(),
                  static_cast<long long>(s.step()), lawName(s.law()), statusName(s.status()));
    out += buf;
    std::snprintf(buf, sizeof buf, "  mode       %-20s failsafes %s\n", s.vehicle_mode_label().c_str(),
                  s.failsafes_active().size() == 0 ? "none" : s.failsafes_active().c_str());
    out += buf;
    if (s.refusals() > 0) {
      std::snprintf(buf, sizeof buf, "  refused    %lld so far; last: %s (%s): %s\n", static_cast<long long>(s.refusals()),
                    s.refusal_code().c_str(), s.refusal_field().c_str(), s.refusal_reason().c_str());
      out += buf;
    }
    std::snprintf(buf, sizeof buf, "  solver     %.2f ms   fallbacks %lld   deadline misses %lld\n", s.solve_time_ms(),
                  static_cast<long long>(s.fallbacks()), static_cast<long long>(s.deadline_misses()));
    out += buf;
    std::snprintf(buf, sizeof buf, "  setpoint   #%u  (%.2f, %.2f, %.2f m; yaw %.2f rad)  age %.1f s%s\n",
                  s.setpoint_sequence(), s.eta_d()[0], s.eta_d()[1], s.eta_d()[2], s.eta_d()[5], s.setpoint_age_s(),
                  s.holding_last_setpoint() ? "  HOLDING LAST SETPOINT" : "");
    out += buf;
  }
  if (m.state && m.status) {
    const model::State x = service::stateOf(*m.state);
    const model::Vec6 e = model::poseError(x.head<6>(), service::vec6(m.status->eta_d()));
    std::snprintf(buf, sizeof buf, "  pose       (%.2f, %.2f, %.2f m; yaw %.2f rad)   error %.3f m, %.3f rad\n", x(0), x(1),
                  x(2), x(5), e.head<3>().norm(), e.tail<3>().norm());
    out += buf;
  }
  if (m.alloc) {
    const auto& a = *m.alloc;
    out += "  thrusters ";
    for (int i = 0; i < std::min<int>(a.thruster_count(), 16); ++i) {
      const auto k = static_cast<size_t>(i);
      std::snprintf(buf, sizeof buf, " %+5.2f%s", a.thrust()[k], !a.healthy()[k] ? "(FAILED)" : a.saturated()[k] ? "(SAT)" : "");
      out += buf;
    }
    out += " N\n";
  }
  return out;
}

// The monitor through the station: its snapshot, polled. With --heartbeat
// the monitor is the heartbeat itself, so it talks DDS (a station may run
// with --no-heartbeat).
std::optional<int> monitorViaStation(const MonitorFlags& f) {
  const auto s = stationFor(f.op, f.heartbeat);
  if (!s) return std::nullopt;
  const auto t0 = Clock::now();
  const bool tty = isatty(STDOUT_FILENO) != 0 && !f.json;
  for (bool first = true; !g_stop; first = false) {
    const station::HttpResult r = station::httpRequest(s->host, s->port, "GET", "/api/snapshot", s->token, "", 5.0);
    if (r.status != 200) {
      if (first && r.status == 0) {
        std::fprintf(stderr, "holdfast monitor: the station (pid %lld) did not answer (%s); listening over DDS\n", s->pid,
                     r.error.c_str());
        return std::nullopt;
      }
      std::fprintf(stderr, "holdfast monitor: the station answered HTTP %d %s\n", r.status, r.body.c_str());
      return 1;
    }
    if (f.json) {
      std::cout << r.body << std::flush;
    } else {
      const auto fld = [&](const char* k) { return jsonField(r.body, k); };
      std::cout << (tty ? "\033[H\033[2J" : "") << "Holdfast monitor (through the station, pid " << s->pid << ")\n"
                << "  link       " << fld("link") << "  age " << fld("link_age_s") << " s   outages " << fld("link_outages") << "\n"
                << "  vehicle    t = " << fld("sim_time_s") << " s (step " << fld("step") << ")   law " << fld("law")
                << "   status " << fld("status") << "\n"
                << "  mode       " << fld("vehicle_mode") << "   failsafes " << (fld("failsafes_active").empty() ? "none" : fld("failsafes_active")) << "\n"
                << "  solver     " << fld("solve_ms") << " ms   fallbacks " << fld("fallbacks") << "\n"
                << "  error      " << fld("position_error_m") << " m, " << fld("attitude_error_rad") << " rad\n" << std::flush;
    }
    if (f.once) return jsonField(r.body, "link") == "no data" ? 1 : 0;
    if (f.duration_s > 0.0 && since(t0) >= f.duration_s) return 0;
    std::this_thread::sleep_for(std::chrono::duration<double>(f.interval_s));
  }
  return 0;
}

int runMonitor(const MonitorFlags& f) {
  const auto ops_spec = loadOperations("monitor", f.op.config_file);
  if (!ops_spec) return 2;
  installStop();
  if (const auto rc = monitorViaStation(f)) return *rc;
  auto participant = participantFor("monitor", f.op, f.heartbeat ? "holdfast-operator" : "holdfast-monitor");
  if (!participant) return 2;
  transport::Notifier notifier;
  // --heartbeat: the operator heartbeat of the link failsafe (docs/operations.md).
  std::unique_ptr<transport::Writer<msg::OperatorCommand>> heartbeat_out;
  const uint64_t hb_epoch = service::bootEpoch();
  uint64_t hb_sequence = 0;
  Clock::time_point next_heartbeat = Clock::now();
  const auto heartbeat = [&] {
    if (!heartbeat_out || Clock::now() < next_heartbeat) return;
    next_heartbeat = Clock::now() + std::chrono::seconds(1);
    heartbeat_out->write(service::makeHeartbeat("operator-heartbeat", hb_epoch, ++hb_sequence));
  };
  std::unique_ptr<transport::Reader<msg::LinkControllerStatus>> status_in;
  std::unique_ptr<transport::Reader<msg::LinkAllocatorStatus>> alloc_in;
  std::unique_ptr<transport::Reader<msg::VehicleState>> state_in;
  try {
    status_in = participant->reader<msg::LinkControllerStatus>(t::kControllerStatusLink, "link", &notifier, transport::Ordering::kAny);
    alloc_in = participant->reader<msg::LinkAllocatorStatus>(t::kAllocatorStatusLink, "link", &notifier, transport::Ordering::kAny);
    state_in = participant->reader<msg::VehicleState>(t::kVehicleStateTelemetry, "link", &notifier, transport::Ordering::kAny);
    if (f.heartbeat) heartbeat_out = participant->writer<msg::OperatorCommand>(t::kOperatorCommand, "operator");
  } catch (const transport::TransportError& e) {
    std::fprintf(stderr, "holdfast monitor: %s\n", e.what());
    return 2;
  }
  VehicleView m;
  m.link_timeout_s = ops_spec->link_timeout_s;
  const auto drain = [&] {
    msg::ControllerStatus s;
    msg::AllocatorStatus a;
    msg::VehicleState v;
    Clock::time_point at;
    while (takeStatus(*status_in, &s, &at)) m.add(s, at);
    while (takeStatus(*alloc_in, &a, &at)) m.add(a, at);
    while (state_in->take(&v, &at)) m.add(v, at);
  };
  const bool tty = isatty(STDOUT_FILENO) != 0 && !f.json;
  const auto t0 = Clock::now();
  if (f.once) {
    const auto until = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(f.wait_s));
    while (!g_stop && Clock::now() < until && !(m.status && m.state && m.alloc)) {
      notifier.waitUntil(std::min(until, Clock::now() + std::chrono::milliseconds(50)));
      drain();
    }
    std::cout << (f.json ? service::snapshotJson(m, Clock::now()) + "\n" : snapshotText(m));
    return m.last_rx ? 0 : 1;
  }
  auto next = Clock::now();
  while (!g_stop && (f.duration_s <= 0.0 || since(t0) < f.duration_s)) {
    next += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(f.interval_s));
    while (!g_stop && Clock::now() < next) {
      notifier.waitUntil(std::min(next, next_heartbeat));
      drain();
      heartbeat();
    }
    if (f.json) {
      std::cout << service::snapshotJson(m, Clock::now()) << std::endl;
    } else {
      std::cout << (tty ? "\033[H\033[2J" : "") << snapshotText(m) << std::flush;
    }
  }
  return 0;
}

}  // namespace

void addOperatorCommands(CLI::App& root, std::vector<Command>& out) {
  auto sp = std::make_shared<SetpointFlags>();
  CLI::App* s = root.add_subcommand(
      "setpoint", "Topside: send the vehicle a new pose to hold (validated against the configuration's operations {}), "
                  "then wait until its status echoes it. Exit 0 echoed, 1 not echoed in time, 2 refused input.");
  s->add_option("pose", sp->pose, "x,y,z,phi,theta,psi (m, inertial NED; rad; yaw is wrapped)")->required();
  addOperatorFlags(s, &sp->op);
  s->add_option("--timeout", sp->timeout_s, "Seconds to wait for the echo (default operations.setpoint_ack_timeout_s)")
      ->check(CLI::Range(0.0, 600.0));
  s->add_option("--linger", sp->linger_s, "Seconds to stay after the echo, so that topside readers matching late "
                "(a logger) get the setpoint too")->check(CLI::Range(0.0, 60.0))->capture_default_str();
  s->add_option("--sequence", sp->sequence, "Use this sequence number instead of the vehicle's + 1 (tests, scripts)")->check(CLI::Range(1LL, 4294967295LL));
  s->add_option("--epoch", sp->epoch, "Send as this boot epoch of the source (tests: an old epoch and sequence "
                "must be refused); default: now");
  s->add_flag("--json", sp->json, "Print the outcome as one JSON object");
  out.push_back({s, [sp] { return runSetpoint(*sp); }});

  for (const ops::CommandKind kind : {ops::CommandKind::kArm, ops::CommandKind::kDisarm, ops::CommandKind::kEstop,
                                      ops::CommandKind::kReset}) {
    auto cf = std::make_shared<ModeCommandFlags>();
    cf->kind = kind;
    const char* help = kind == ops::CommandKind::kArm      ? "Topside: arm the vehicle (the arming checks must pass: docs/operations.md)"
                       : kind == ops::CommandKind::kDisarm ? "Topside: disarm the vehicle (neutral thrust)"
                       : kind == ops::CommandKind::kEstop  ? "Topside: E-stop (neutral thrust, latched until reset; never refused, sent until echoed)"
                                                           : "Topside: leave ESTOP (the vehicle is then DISARMED)";
    CLI::App* c = root.add_subcommand(ops::commandName(kind), std::string(help) +
                                      ". Waits for the vehicle's echo: exit 0 applied, 1 not echoed in time, 2 refused or bad input.");
    addOperatorFlags(c, &cf->op);
    c->add_option("--timeout", cf->timeout_s, "Seconds to wait for the echo")->check(CLI::Range(0.0, 600.0))->capture_default_str();
    c->add_option("--sequence", cf->sequence, "Use this sequence number (tests, scripts)")->check(CLI::Range(1LL, 4294967295LL));
    c->add_option("--epoch", cf->epoch, "Send as this boot epoch of the source (tests); default: now");
    c->add_flag("--json", cf->json, "Print the outcome as one JSON object");
    out.push_back({c, [cf] { return runModeCommand(*cf); }});
  }

  auto mf = std::make_shared<MonitorFlags>();
  CLI::App* m = root.add_subcommand(
      "monitor", "Topside: live view of the vehicle (pose error, active law, solve time, fallbacks, thrusters, link age)");
  addOperatorFlags(m, &mf->op);
  m->add_flag("--once", mf->once, "Print one snapshot and exit (1 when nothing arrived within --wait)");
  m->add_flag("--json", mf->json, "JSON: one object (--once) or one line per refresh");
  m->add_option("--interval", mf->interval_s, "Refresh period, s")->check(CLI::Range(0.05, 60.0))->capture_default_str();
  m->add_option("--wait", mf->wait_s, "--once: seconds to wait for the vehicle")->check(CLI::Range(0.0, 600.0))->capture_default_str();
  m->add_option("--duration", mf->duration_s, "Stop after this many seconds (0: until Ctrl-C)")->check(CLI::Range(0.0, 1e6));
  m->add_flag("--heartbeat", mf->heartbeat, "Also send the operator heartbeat (1 Hz) that the vehicle's link failsafe "
              "watches; identity holdfast-operator under --secure");
  out.push_back({m, [mf] { return runMonitor(*mf); }});
}

}  // namespace holdfast::cli
