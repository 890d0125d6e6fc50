// The station (issue #13) with real processes and real clients: its HTTP
// API, a real-time SIL seen in headless Chromium and through Foxglove's own
// protocol client, and the CLI tools going through it.
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <gtest/gtest.h>
#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <thread>

#include "services/station/station_client.h"
#include "tests/support/background.h"
#include "tests/support/process.h"
#include "tests/support/sil_run.h"
#include "tests/support/skip.h"
#include "tests/support/temp_dir.h"

namespace holdfast {
namespace {

using testing::Background;
using testing::binary;
using testing::cli;
using testing::runCommand;
using testing::sourcePath;

struct RunningStation {
  std::unique_ptr<Background> process;
  std::string host = "127.0.0.1";
  int port = 0, foxglove_port = 0;
  std::string token, url, log;
  bool ok = false;
  std::string why;
};

// `holdfast-station` on free ports for this domain; its station file in the
// test's own directory (HOLDFAST_STATION_DIR, inherited by every tool the
// test runs).
RunningStation startStation(const testing::TempDir& dir, int domain, const std::string& extra = "",
                            bool foxglove = true) {
  setenv("HOLDFAST_STATION_DIR", dir.path().c_str(), 1);
  ::chmod(dir.path().c_str(), 0700);  // the station keeps its token only in a private directory
  RunningStation s;
  s.log = dir.file("topside.lcm");
  s.process = std::make_unique<Background>(binary("holdfast-station") + " --domain " + std::to_string(domain) +
                                               " --listen 127.0.0.1:0 --foxglove " + (foxglove ? "127.0.0.1:0" : "off") + " --out " + s.log +
                                               " " + extra,
                                           dir.file("station.out"), dir.file("station.err"));
  if (!s.process->waitForOutput("READY holdfast-station", 30.0)) {
    s.why = "the station did not start: " + s.process->stdoutText() + s.process->stderrText();
    return s;
  }
  const std::string out = s.process->stdoutText();
  const size_t u = out.find("console  ");
  s.url = out.substr(u + 9, out.find('\n', u) - u - 9);
  const size_t colon = s.url.find(':', 7), slash = s.url.find('/', colon);
  s.port = std::stoi(s.url.substr(colon + 1, slash - colon - 1));
  s.token = s.url.substr(s.url.find("token=") + 6);
  const size_t f = out.find("foxglove ws://127.0.0.1:");
  if (f != std::string::npos) s.foxglove_port = std::stoi(out.substr(f + 24));
  s.ok = s.port > 0 && s.token.size() == 48;
  if (!s.ok) s.why = "unexpected banner: " + out;
  return s;
}

station::HttpResult request(const RunningStation& s, const std::string& method, const std::string& target,
                            const std::string& token, const std::string& body = "") {
  return station::httpRequest(s.host, s.port, method, target, token, body, 15.0);
}

google::protobuf::Struct parseJson(const std::string& text) {
  google::protobuf::Struct out;
  EXPECT_TRUE(google::protobuf::util::JsonStringToMessage(text, &out).ok()) << text.substr(0, 500);
  return out;
}

const google::protobuf::Value& at(const google::protobuf::Struct& s, const std::string& k) {
  static const google::protobuf::Value none;
  const auto it = s.fields().find(k);
  return it == s.fields().end() ? none : it->second;
}

// The npm clients (tests/web/package.json), installed by `tools/holdfast setup`.
bool webClientsInstalled(std::string* why) {
  if (!std::filesystem::exists(sourcePath("tests/web/node_modules/puppeteer-core")) ||
      !std::filesystem::exists(sourcePath("tests/web/node_modules/@foxglove/ws-protocol"))) {
    *why = "tests/web/node_modules is missing: tools/holdfast test installs it (npm ci in tests/web)";
    return false;
  }
  if (runCommand("node --version").exit_code != 0) {
    *why = "node is not installed";
    return false;
  }
  return true;
}

// The CSV row of a step (the vehicle's own record of its true state).
std::vector<double> poseAtStep(const testing::Csv& c, long long step) {
  for (size_t k = 0; k < c.rows.size(); ++k) {
    if (static_cast<long long>(c.at(k, "step")) == step) {
      return {c.at(k, "x"), c.at(k, "y"), c.at(k, "z"), c.at(k, "phi"), c.at(k, "theta"), c.at(k, "psi")};
    }
  }
  return {};
}

// A real-time SIL on its own domain, a station beside it once the vehicle
// armed, and `client` run against both; the station is stopped after it.
struct SilWithStation {
  testing::SilRun run;
  RunningStation station;
  bool armed = false;
  int station_exit = -1;
  std::string station_out;
};

SilWithStation silWithStation(const testing::TempDir& runs, int domain, int duration_s, bool foxglove,
                              const std::function<void(const RunningStation&)>& client) {
  SilWithStation out;
  out.run = testing::sil(runs, "--realtime --duration " + std::to_string(duration_s) + " --domain " + std::to_string(domain),
                         [&](const std::string& dir) {
                           // The arming needs the navigation filter: about 1 s.
                           out.armed = testing::waitForLog(dir, "holdfast-controller", "mode: ARMED");
                           out.station = startStation(runs, domain, "", foxglove);
                           if (!out.station.ok) return;
                           client(out.station);
                           out.station_exit = out.station.process->stop();
                           out.station_out = out.station.process->stdoutText();
                         });
  return out;
}

std::string nodeClient(const std::string& script_and_args) {
  return "cd " + sourcePath("tests/web") + " && node " + script_and_args;
}

TEST(Station, ApiChecksTheTokenFirstAndTakesCommandsOnlyByPost) {
  testing::TempDir dir;
  const int domain = testing::freeDomain();
  RunningStation s = startStation(dir, domain);
  ASSERT_TRUE(s.ok) << s.why;
  // The station file: where the local tools find it, readable by this user only.
  struct stat st {};
  ASSERT_EQ(::stat((dir.path() / ("station-domain" + std::to_string(domain) + ".json")).c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);

  // The token before anything else: a body that is not JSON, a GET, an
  // unknown API are all 403 without it.
  EXPECT_EQ(request(s, "POST", "/api/arm", "", "not json").status, 403);
  EXPECT_EQ(request(s, "POST", "/api/estop", std::string(48, 'a')).status, 403);
  EXPECT_EQ(request(s, "GET", "/api/arm", "").status, 403);
  EXPECT_EQ(request(s, "GET", "/api/nothing", "").status, 403);
  EXPECT_EQ(request(s, "GET", "/api/snapshot", "").status, 403);
  // With it: commands by POST only.
  const auto get = request(s, "GET", "/api/arm", s.token);
  EXPECT_EQ(get.status, 405) << get.body;
  EXPECT_NE(get.body.find("POST only"), std::string::npos) << get.body;
  EXPECT_EQ(request(s, "POST", "/api/nothing", s.token, "{}").status, 404);
  const auto short_pose = request(s, "POST", "/api/setpoint", s.token, "{\"pose\":[1,2]}");
  EXPECT_EQ(short_pose.status, 400);
  EXPECT_NE(short_pose.body.find("pose: 2 numbers"), std::string::npos) << short_pose.body;
  const auto bad_field = request(s, "POST", "/api/setpoint", s.token, "{\"poze\":[1,2,3,4,5,6]}");
  EXPECT_EQ(bad_field.status, 400);
  EXPECT_NE(bad_field.body.find("poze"), std::string::npos) << bad_field.body;
  const auto outside = request(s, "POST", "/api/setpoint", s.token, "{\"pose\":[100,0,0,0,0,0]}");
  EXPECT_EQ(outside.status, 400);
  EXPECT_NE(outside.body.find("x = 100"), std::string::npos) << outside.body;
  // No vehicle on this domain: nothing is sent, and it says so.
  const auto novehicle = request(s, "POST", "/api/setpoint", s.token, "{\"pose\":[1,0,0,0,0,0],\"timeout_s\":0.5}");
  EXPECT_EQ(novehicle.status, 503);
  EXPECT_NE(novehicle.body.find("nothing sent"), std::string::npos) << novehicle.body;
  const auto snap = request(s, "GET", "/api/snapshot", s.token);
  EXPECT_EQ(snap.status, 200);
  EXPECT_EQ(at(parseJson(snap.body), "link").string_value(), "no data") << snap.body;
  // The page itself needs no token (it holds no data), and only its own files are served.
  const auto page = request(s, "GET", "/", "");
  EXPECT_EQ(page.status, 200);
  EXPECT_NE(page.body.find("E-STOP"), std::string::npos);
  EXPECT_EQ(request(s, "GET", "/console.js", "").status, 200);
  EXPECT_EQ(request(s, "GET", "/../../etc/passwd", "").status, 404);
  EXPECT_EQ(request(s, "GET", "/.hidden", "").status, 404);

  EXPECT_EQ(s.process->stop(), 0) << s.process->stderrText();
  EXPECT_FALSE(std::filesystem::exists(dir.path() / ("station-domain" + std::to_string(domain) + ".json")))
      << "the station file outlived the station";
  const std::string out = s.process->stdoutText();
  EXPECT_NE(out.find("\"forbidden\":5"), std::string::npos) << out;
}

TEST(Station, ListensBeyondLoopbackOnlyWithATokenFile) {
  testing::TempDir dir;
  const std::string d = " --domain " + std::to_string(testing::freeDomain()) + " --out off --duration 1 --foxglove off";
  const auto open = runCommand(binary("holdfast-station") + " --listen 0.0.0.0:0" + d);
  EXPECT_EQ(open.exit_code, 2) << open.output;
  EXPECT_NE(open.output.find("--token-file"), std::string::npos) << open.output;
  {
    std::ofstream(dir.file("short.token")) << "abc\n";
  }
  const auto shortt = runCommand(binary("holdfast-station") + " --listen 0.0.0.0:0 --token-file " + dir.file("short.token") + d);
  EXPECT_EQ(shortt.exit_code, 2) << shortt.output;
  EXPECT_NE(shortt.output.find(dir.file("short.token")), std::string::npos) << shortt.output;
  EXPECT_NE(shortt.output.find("at least 16"), std::string::npos) << shortt.output;
  const auto noport = runCommand(binary("holdfast-station") + " --listen 127.0.0.1" + d);
  EXPECT_EQ(noport.exit_code, 2) << noport.output;
  EXPECT_NE(noport.output.find("--listen: '127.0.0.1' is not ADDR:PORT"), std::string::npos) << noport.output;
  {
    std::ofstream(dir.file("good.token")) << "0123456789abcdef0123\n";
  }
  setenv("HOLDFAST_STATION_DIR", dir.path().c_str(), 1);
  ::chmod(dir.path().c_str(), 0700);
  const auto good = runCommand(binary("holdfast-station") + " --listen 0.0.0.0:0 --token-file " + dir.file("good.token") + d);
  EXPECT_EQ(good.exit_code, 0) << good.output;
  EXPECT_NE(good.output.find("token=0123456789abcdef0123"), std::string::npos) << good.output;
}

TEST(Station, ConsoleInHeadlessChromiumShowsTheVehicleAndCommandsIt) {
  std::string why;
  ASSERT_TRUE(webClientsInstalled(&why)) << why;
  testing::TempDir runs;
  const int domain = testing::freeDomain();
  const std::string shots = sourcePath("runs/station-console-test");
  std::filesystem::create_directories(shots);
  testing::CommandResult browser;
  const SilWithStation w = silWithStation(runs, domain, 40, false, [&](const RunningStation& s) {
    browser = runCommand(nodeClient("console_test.mjs '" + s.url + "' " + shots), false);
  });
  const testing::SilRun& r = w.run;
  ASSERT_TRUE(w.armed) << r.report();
  ASSERT_TRUE(w.station.ok) << w.station.why;
  if (browser.exit_code == 77) HOLDFAST_SKIP("browser-unavailable", browser.output);
  ASSERT_EQ(r.exit_code, 0) << r.report();
  std::printf("%s\n", browser.output.c_str());
  ASSERT_EQ(browser.exit_code, 0) << browser.output;
  const auto j = parseJson(browser.output);
  EXPECT_TRUE(at(j, "passed").bool_value()) << browser.output;
  // The pose the page showed is the vehicle's at the step it showed (to the
  // 3 decimals it prints).
  const auto& shown = at(j, "displayed").struct_value();
  const long long step = static_cast<long long>(at(shown, "step").number_value());
  const std::vector<double> truth = poseAtStep(testing::readCsv(r.csv), step);
  ASSERT_EQ(truth.size(), 6u) << "step " << step << " is not in the run's CSV";
  const auto& eta = at(shown, "eta").list_value();
  ASSERT_EQ(eta.values_size(), 6);
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(eta.values(i).number_value(), truth[static_cast<size_t>(i)], 5.1e-4) << i;
  EXPECT_TRUE(std::filesystem::exists(shots + "/console.png"));
  // The E-stop reached the vehicle: the run ends in ESTOP.
  EXPECT_NE(r.json.find("\"vehicle_mode_final\":\"ESTOP\""), std::string::npos) << r.json;
}

TEST(Station, FoxgloveClientDecodesTheVehicleStateWithTheAdvertisedSchema) {
  std::string why;
  ASSERT_TRUE(webClientsInstalled(&why)) << why;
  testing::TempDir runs;
  const int domain = testing::freeDomain();
  testing::CommandResult fox;
  const SilWithStation w = silWithStation(runs, domain, 20, true, [&](const RunningStation& s) {
    fox = runCommand(nodeClient("foxglove_client.mjs ws://127.0.0.1:" + std::to_string(s.foxglove_port) +
                                " rt/holdfast/vehicle_state_telemetry 20 15"),
                     false);
  });
  const testing::SilRun& r = w.run;
  ASSERT_TRUE(w.station.ok) << w.station.why;
  ASSERT_EQ(r.exit_code, 0) << r.report();
  ASSERT_EQ(fox.exit_code, 0) << fox.output;
  const auto j = parseJson(fox.output);
  EXPECT_EQ(at(at(j, "server_info").struct_value(), "name").string_value(), "holdfast-station") << fox.output;
  EXPECT_EQ(at(j, "subprotocol").string_value(), "foxglove.websocket.v1");
  std::set<std::string> topics;
  for (const auto& c : at(j, "channels").list_value().values()) {
    EXPECT_EQ(at(c.struct_value(), "encoding").string_value(), "protobuf");
    topics.insert(at(c.struct_value(), "topic").string_value());
  }
  for (const char* t : {"rt/holdfast/vehicle_state_telemetry", "rt/holdfast/controller_status_link", "rt/holdfast/allocator_status_link",
                        "rt/holdfast/event", "rt/holdfast/setpoint", "rt/holdfast/operator_command"}) {
    EXPECT_EQ(topics.count(t), 1u) << t << " not advertised: " << fox.output.substr(0, 800);
  }
  EXPECT_EQ(at(j, "schema_name").string_value(), "holdfast.telemetry.VehicleState");
  // Each decoded sample is the vehicle's true state at its step, exactly.
  const testing::Csv csv = testing::readCsv(r.csv);
  const auto& samples = at(j, "samples").list_value();
  ASSERT_EQ(samples.values_size(), 20);
  long long prev = -1;
  for (const auto& v : samples.values()) {
    const auto& m = at(v.struct_value(), "message").struct_value();
    const long long step = static_cast<long long>(at(m, "step").number_value());
    EXPECT_GT(step, prev);
    prev = step;
    const std::vector<double> truth = poseAtStep(csv, step);
    ASSERT_EQ(truth.size(), 6u) << step;
    const auto& eta = at(m, "eta").list_value();
    ASSERT_EQ(eta.values_size(), 6);
    for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(eta.values(i).number_value(), truth[static_cast<size_t>(i)]) << step << " " << i;
  }
}

TEST(Station, ToolsGoThroughTheStationAndItRecordsTheLink) {
  testing::TempDir runs;
  const int domain = testing::freeDomain();
  const std::string dom = " --domain " + std::to_string(domain);
  testing::CommandResult sp, estop, arm, reset, arm2, mon, direct;
  const SilWithStation w = silWithStation(runs, domain, 20, true, [&](const RunningStation&) {
    sp = runCommand(cli() + " setpoint 0.5,0,0.2,0,0,0" + dom);
    estop = runCommand(cli() + " estop --json" + dom, false);
    arm = runCommand(cli() + " arm" + dom);
    reset = runCommand(cli() + " reset" + dom);
    arm2 = runCommand(cli() + " arm" + dom);
    mon = runCommand(cli() + " monitor --once --json" + dom, false);
    direct = runCommand(cli() + " setpoint 0.4,0,0.2,0,0,0 --no-station" + dom);
  });
  const testing::SilRun& r = w.run;
  ASSERT_TRUE(w.station.ok) << w.station.why;
  ASSERT_EQ(r.exit_code, 0) << r.report();
  EXPECT_EQ(sp.exit_code, 0) << sp.output;
  EXPECT_NE(sp.output.find("through the station"), std::string::npos) << sp.output;
  EXPECT_EQ(estop.exit_code, 0) << estop.output;
  EXPECT_NE(estop.output.find("\"vehicle_mode\":\"ESTOP\""), std::string::npos) << estop.output;
  // Applied means both latches have it: the controller's mode and the allocator's own.
  EXPECT_NE(estop.output.find("\"allocator_latched\":true"), std::string::npos) << estop.output;
  EXPECT_EQ(arm.exit_code, 2) << arm.output;  // refused: the E-stop is latched
  EXPECT_NE(arm.output.find("estop_latched"), std::string::npos) << arm.output;
  EXPECT_EQ(reset.exit_code, 0) << reset.output;
  EXPECT_EQ(arm2.exit_code, 0) << arm2.output;
  EXPECT_EQ(mon.exit_code, 0) << mon.output;
  EXPECT_NE(mon.output.find("\"vehicle_mode\":\"ARMED\""), std::string::npos) << mon.output;
  EXPECT_EQ(direct.exit_code, 0) << direct.output;
  EXPECT_EQ(direct.output.find("through the station"), std::string::npos) << direct.output;
  EXPECT_EQ(w.station_exit, 0);
  EXPECT_NE(w.station_out.find("\"commands\":4"), std::string::npos) << w.station_out;
  EXPECT_NE(w.station_out.find("\"setpoints\":1"), std::string::npos) << w.station_out;
  // The topside log has what crossed the link, both setpoints among it.
  const auto info = runCommand(cli() + " log info --json " + w.station.log, false);
  ASSERT_EQ(info.exit_code, 0) << info.output;
  const auto j = parseJson(info.output);
  const auto& ch = at(j, "channels").struct_value();
  const auto events = [&](const char* topic) { return at(at(ch, topic).struct_value(), "events").number_value(); };
  EXPECT_GE(events("rt/holdfast/setpoint"), 2) << info.output;
  EXPECT_GE(events("rt/holdfast/vehicle_state_telemetry"), 10) << info.output;  // 10 Hz while the tools ran
  EXPECT_GE(events("rt/holdfast/operator_command"), 10) << info.output;  // the 2 Hz heartbeat and the commands
  EXPECT_GE(events("rt/holdfast/event"), 3) << info.output;             // arm, E-stop, reset, arm
}

// ---------------------------------------------------------------- the link
// This host's first non-loopback IPv4 address (Fast DDS' interface allow-list
// takes only addresses an interface has), or "".
std::string lanAddress() {
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return "";
  std::string out;
  for (ifaddrs* i = list; i != nullptr && out.empty(); i = i->ifa_next) {
    if (i->ifa_addr == nullptr || i->ifa_addr->sa_family != AF_INET || (i->ifa_flags & IFF_LOOPBACK) || !(i->ifa_flags & IFF_UP)) continue;
    char buf[INET_ADDRSTRLEN] = {};
    inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(i->ifa_addr)->sin_addr, buf, sizeof buf);
    out = buf;
  }
  freeifaddrs(list);
  return out;
}

// Issue #13: the split deployment on one host. The vehicle's processes on
// 127.0.0.1 and shared memory (vehicle.xml); holdfast-link its one
// participant on the link, here this host's LAN address; the station with
// topside.xml on the same address, probing the vehicle's first participant
// id only. (deploy/netns/split-test does the same across two namespaces
// and a shaped veth, as root.)
TEST(Link, TheTopsideSeesOnlyTheBridgeAndTheOperatorStillCommandsThroughIt) {
  const std::string lan = lanAddress();
  if (lan.empty()) HOLDFAST_SKIP("no-lan-address", "this host has no non-loopback IPv4 address to put the link on");
  testing::TempDir runs;
  const int domain = testing::freeDomain();
  setenv("HOLDFAST_DDS_PEER_IDS", "1", 1);
  RunningStation st;
  bool armed = false, link_ok = false;
  station::HttpResult setpoint, info;
  const testing::SilRun r = testing::sil(
      runs,
      "--realtime --duration 25 --domain " + std::to_string(domain) + " --dds-profile " + sourcePath("deploy/dds/vehicle.xml") +
          " --link-peer " + lan + " --link-interface " + lan,
      [&](const std::string& dir) {
        armed = testing::waitForLog(dir, "holdfast-controller", "mode: ARMED");
        st = startStation(runs, domain, "--dds-profile " + sourcePath("deploy/dds/topside.xml") + " --peer " + lan + " --interface " + lan,
                          false);
        if (!st.ok) return;
        for (int i = 0; i < 150 && !link_ok; ++i) {
          link_ok = at(parseJson(request(st, "GET", "/api/snapshot", st.token).body), "link").string_value() == "ok";
          if (!link_ok) std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
        if (link_ok) setpoint = request(st, "POST", "/api/setpoint", st.token, "{\"pose\":[0.5,0,0,0,0,0],\"timeout_s\":5}");
        info = request(st, "GET", "/api/info", st.token);
        st.process->stop();
      });
  unsetenv("HOLDFAST_DDS_PEER_IDS");
  ASSERT_TRUE(armed) << r.report();
  ASSERT_TRUE(st.ok) << st.why;
  ASSERT_EQ(r.exit_code, 0) << r.report();
  EXPECT_TRUE(link_ok) << "no vehicle state reached the station through holdfast-link within 15 s";
  EXPECT_EQ(setpoint.status, 200) << setpoint.body;
  // Of the vehicle's eight participants, the station discovered the link
  // bridge's only.
  std::vector<std::string> seen;
  const google::protobuf::Struct info_json = parseJson(info.body);
  for (const auto& v : at(info_json, "participants").list_value().values()) seen.push_back(v.string_value());
  EXPECT_EQ(seen, std::vector<std::string>{"holdfast-link"}) << info.body;
  // The bridge relayed the telemetry one way and the setpoint the other.
  const std::string stats = testing::processJson(r.json, "holdfast-link");
  const size_t tel = stats.find("\"topic\":\"rt/holdfast/vehicle_state_telemetry\"");
  const size_t sp = stats.find("\"topic\":\"rt/holdfast/setpoint\"");
  ASSERT_NE(tel, std::string::npos) << stats;
  ASSERT_NE(sp, std::string::npos) << stats;
  EXPECT_GT(testing::number(stats, "relayed", tel), 50.0) << stats;
  EXPECT_EQ(testing::number(stats, "relayed", sp), 1.0) << stats;
}

TEST(Link, MissingAddressesAndTopsideAddressesOnTheVehicleProfileAreNamedErrors) {
  testing::TempDir dir;
  const std::string config = sourcePath("deploy/config/sasuv6.pbtxt");
  const std::string vehicle_xml = sourcePath("deploy/dds/vehicle.xml");
  // holdfast-link without the topside's address.
  const auto no_peer = runCommand("env -u HOLDFAST_LINK_PEERS " + binary("holdfast-link") + " --config " + config +
                                  " --dds-profile " + vehicle_xml + " --ready-timeout 1");
  EXPECT_EQ(no_peer.exit_code, 2) << no_peer.output;
  EXPECT_NE(no_peer.output.find("--link-peer"), std::string::npos) << no_peer.output;
  EXPECT_NE(no_peer.output.find("HOLDFAST_LINK_PEERS"), std::string::npos) << no_peer.output;
  // An interface address this computer does not have (192.0.2.0/24 is
  // TEST-NET-1): Fast DDS would bind nothing and the bridge wait forever.
  const auto no_iface = runCommand(binary("holdfast-link") + " --config " + config + " --dds-profile " + vehicle_xml +
                                   " --link-peer 192.0.2.1 --link-interface 192.0.2.77 --ready-timeout 1");
  EXPECT_EQ(no_iface.exit_code, 2) << no_iface.output;
  EXPECT_NE(no_iface.output.find("--link-interface 192.0.2.77 is not an address of this computer"), std::string::npos)
      << no_iface.output;
  // A vehicle process given the topside's address (an old vehicle.env):
  // refused, naming the profile and where the link's address belongs.
  const auto old_env = runCommand("HOLDFAST_DDS_PEERS=10.0.0.1 " + binary("holdfast-disturbance") + " --config " + config +
                                  " --dds-profile " + vehicle_xml + " --ready-timeout 1");
  EXPECT_EQ(old_env.exit_code, 2) << old_env.output;
  EXPECT_NE(old_env.output.find("holdfast_participant"), std::string::npos) << old_env.output;
  EXPECT_NE(old_env.output.find("10.0.0.1"), std::string::npos) << old_env.output;
  EXPECT_NE(old_env.output.find("HOLDFAST_LINK_PEERS"), std::string::npos) << old_env.output;
}

}  // namespace
}  // namespace holdfast
