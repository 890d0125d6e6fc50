// The operator's tools against a real-time SIL on this machine (sil.xml):
// a setpoint is echoed and then held, bad input is refused before anything is
// sent, a setpoint outside the box from a raw DDS publisher is refused by the
// vehicle, and the monitor's snapshot says all of it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <thread>

#include "common/transport/transport.h"
#include "idl/Setpoint.h"
#include "tests/support/sil_run.h"

namespace holdfast {
namespace {

using testing::cli;
using testing::number;
using testing::processJson;
using testing::readCsv;
using testing::runCommand;
using testing::sil;

int freshDomain() { return testing::freeDomain(); }

TEST(Operator, SetpointIsEchoedHeldAndBadOnesRefused) {
  testing::TempDir runs;
  const int d = freshDomain();
  const std::string dom = " --domain " + std::to_string(d);
  testing::CommandResult ok, out_of_box, monitor;
  const testing::SilRun r = sil(runs, "--realtime --duration 14" + dom, [&](const std::string& dir) {
    testing::waitForLog(dir, "holdfast-controller", ": ready");  // start-up under load takes seconds
    std::this_thread::sleep_for(std::chrono::seconds(2));
    ok = runCommand(cli() + " setpoint 1,-0.5,0.5,0,0,0.3 --json --linger 0.2" + dom, false);
    out_of_box = runCommand(cli() + " setpoint 0,0,500,0,0,0" + dom);
    // A raw publisher that skips the tool's checks: the vehicle refuses it.
    transport::ParticipantOptions po;
    po.domain = d;
    po.name = "test-rogue";
    po.profiles_file = testing::sourcePath("deploy/dds/sil.xml");
    po.log_warnings = false;
    transport::Participant p(po);
    auto w = p.writer<msg::Setpoint>(transport::topic::kSetpoint, "setpoint");
    for (int i = 0; i < 100 && w->matchedReaders() < 2; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    msg::Setpoint sp;
    sp.sequence_number(99);
    sp.eta_d({0, 0, 500, 0, 0, 0});
    sp.source("test");
    w->write(sp);
    w->waitForAcknowledgments(2.0);
    w.reset();
    std::this_thread::sleep_for(std::chrono::seconds(1));
    monitor = runCommand(cli() + " monitor --once --json" + dom, false);
  });
  ASSERT_EQ(r.exit_code, 0) << r.report();
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("\"echoed\":true"), std::string::npos) << ok.output;
  EXPECT_EQ(number(ok.output, "sequence"), 1);
  EXPECT_EQ(out_of_box.exit_code, 2);
  EXPECT_NE(out_of_box.output.find("z = 500 m is outside the operating box"), std::string::npos) << out_of_box.output;
  // The controller refused the raw one and kept the operator's.
  const std::string ctl = processJson(r.json, "holdfast-controller");
  EXPECT_EQ(number(ctl, "setpoints_refused"), 1) << ctl;
  EXPECT_EQ(monitor.exit_code, 0) << monitor.output;
  EXPECT_NE(monitor.output.find("\"link\":\"ok\""), std::string::npos) << monitor.output;
  EXPECT_EQ(number(monitor.output, "setpoint_sequence"), 1) << monitor.output;
  // Both publishers are gone: the vehicle holds the last setpoint, and says so.
  EXPECT_NE(monitor.output.find("\"holding_last_setpoint\":true"), std::string::npos) << monitor.output;
  const testing::Csv c = readCsv(r.csv);
  ASSERT_GT(c.rows.size(), 600u);
  EXPECT_DOUBLE_EQ(c.at(c.rows.size() - 1, "x_d"), 1.0);
  EXPECT_DOUBLE_EQ(c.at(c.rows.size() - 1, "z_d"), 0.5);
  // And it went there, as well as its navigation knows where it is
  // (realistic sensors: horizontal navigation error p95 about 0.3 m).
  EXPECT_NEAR(c.at(c.rows.size() - 1, "x"), 1.0, 0.5);
  EXPECT_NEAR(c.at(c.rows.size() - 1, "est_x"), 1.0, 0.1);
}

TEST(Operator, WithNoVehicleTheSetpointToolSendsNothingAndFails) {
  const auto r = runCommand(cli() + " setpoint 1,0,0,0,0,0 --timeout 1.5 --domain " + std::to_string(freshDomain()));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("no status from the vehicle"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("nothing sent"), std::string::npos) << r.output;
  const auto m = runCommand(cli() + " monitor --once --json --wait 1 --domain " + std::to_string(freshDomain()), false);
  EXPECT_EQ(m.exit_code, 1) << m.output;
  EXPECT_NE(m.output.find("\"link\":\"no data\""), std::string::npos) << m.output;
}

TEST(Operator, BadFlagsAndConfigsExitTwo) {
  EXPECT_EQ(runCommand(cli() + " setpoint 1,2,3,0,0,nan").exit_code, 2);
  EXPECT_EQ(runCommand(cli() + " setpoint 1,2,3,0,0,0 --config /nonexistent.pbtxt").exit_code, 2);
  EXPECT_EQ(runCommand(cli() + " monitor --once --interval 0").exit_code, 2);
  const auto r = runCommand(cli() + " setpoint 1,2,3,0,0,0 --peer not-an-address --timeout 0.5");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("'not-an-address' is not an IPv4 address"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace holdfast
