// Issue #12 across real processes: the vehicle mode, the operator commands
// and the failsafes in the distributed SIL (five processes over Fast DDS),
// as a user runs them. Counts of periods, never wall-clock asserts.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <thread>

#include "tests/support/sil_run.h"

namespace holdfast {
namespace {

using testing::cli;
using testing::number;
using testing::pidOf;
using testing::readCsv;
using testing::runCommand;
using testing::sil;
using testing::SilRun;

struct Ev {
  double t;
  std::string kind, detail;
};

// The summary's events: [{"t_s":…,"kind":"…","detail":"…"}, …].
std::vector<Ev> eventsOf(const std::string& json) {
  std::vector<Ev> out;
  const size_t p = json.find("\"events\":[");
  if (p == std::string::npos) return out;
  const std::string arr = json.substr(p, json.find(']', p) - p);
  static const std::regex one(R"re(\{"t_s":([-0-9.eE+]+),"kind":"([^"]*)","detail":"([^"]*)"\})re");
  for (std::sregex_iterator it(arr.begin(), arr.end(), one), end; it != end; ++it) {
    out.push_back({std::stod((*it)[1]), (*it)[2], (*it)[3]});
  }
  return out;
}

std::string stringField(const std::string& json, const std::string& key) {
  const size_t p = json.find("\"" + key + "\":\"");
  if (p == std::string::npos) return "";
  const size_t b = p + key.size() + 4;
  return json.substr(b, json.find('"', b) - b);
}

const Ev* find(const std::vector<Ev>& ev, const std::string& kind, const std::string& prefix) {
  for (const Ev& e : ev) {
    if (e.kind == kind && e.detail.rfind(prefix, 0) == 0) return &e;
  }
  return nullptr;
}

double maxApplied(const testing::Csv& c, size_t row) {
  double m = 0.0;
  for (const auto& h : c.header) {
    if (h.rfind("applied_", 0) == 0) m = std::max(m, std::abs(c.at(row, h)));
  }
  return m;
}

TEST(Modes, LinkLossInLockstepSilIsInTheEventsAndAgreesWithSim) {
  testing::TempDir runs;
  const SilRun r = sil(runs, "--inject link@10+8 --duration 25");
  ASSERT_EQ(r.exit_code, 0) << r.report();
  const std::vector<Ev> ev = eventsOf(r.json);
  const Ev* fs = find(ev, "failsafe", "link: hold");
  ASSERT_NE(fs, nullptr) << r.json;
  // The last heartbeat is the step before 10 s (9.98 s); the link timeout is 5 s.
  EXPECT_NEAR(fs->t, 14.98, 1e-9);
  ASSERT_NE(find(ev, "inject", "link@10+8: start"), nullptr) << r.json;
  const Ev* back = find(ev, "failsafe", "link: cleared");
  ASSERT_NE(back, nullptr) << r.json;
  EXPECT_NEAR(back->t, 18.0, 1e-9);
  EXPECT_EQ(stringField(r.json, "vehicle_mode_final"), "ARMED");
  // The same run in one process: the same events at the same times.
  const testing::CommandResult s = runCommand(cli() + " sim --json --no-plot --inject link@10+8 --duration 25", false);
  ASSERT_EQ(s.exit_code, 0) << s.output;
  const std::vector<Ev> sev = eventsOf(s.output);
  ASSERT_EQ(sev.size(), ev.size()) << s.output << "\n" << r.json;
  for (size_t i = 0; i < ev.size(); ++i) {
    EXPECT_EQ(sev[i].t, ev[i].t) << i;
    EXPECT_EQ(sev[i].detail, ev[i].detail) << i;
  }
  EXPECT_EQ(number(s.output, "iae"), number(r.json, "iae"));
}

TEST(Modes, EstopOverDdsIsNeutralWithinTwoPeriodsAndStaysLatchedAcrossAControllerRestart) {
  testing::TempDir runs;
  const int d = testing::freeDomain();
  const std::string dom = " --domain " + std::to_string(d);
  testing::CommandResult estop, arm_in_estop, monitor, stale1, stale2;
  bool armed = false;
  const SilRun r = sil(runs, "--realtime --restart --duration 16" + dom, [&](const std::string& dir) {
    // Timed from the run's progress, not its launch (start-up under load
    // takes seconds).
    armed = testing::waitForLog(dir, "holdfast-controller", "mode: ARMED");
    std::this_thread::sleep_for(std::chrono::seconds(2));
    // A setpoint re-sent with the same source, epoch and sequence is refused.
    stale1 = runCommand(cli() + " setpoint 0.5,0,0,0,0,0 --epoch 42 --sequence 7 --linger 0" + dom);
    stale2 = runCommand(cli() + " setpoint 0.5,0,0,0,0,0 --epoch 42 --sequence 7 --linger 0" + dom);
    estop = runCommand(cli() + " estop --json" + dom, false);
    arm_in_estop = runCommand(cli() + " arm" + dom);
    ::kill(static_cast<pid_t>(pidOf(dir, "holdfast-controller")), SIGKILL);
    std::this_thread::sleep_for(std::chrono::seconds(5));
    monitor = runCommand(cli() + " monitor --once --json --wait 20" + dom, false);
  });
  ASSERT_TRUE(armed) << "the controller never armed: " << r.report();
  EXPECT_EQ(r.exit_code, 1) << "the controller died, even if it came back: " << r.report();
  EXPECT_EQ(stale1.exit_code, 0) << stale1.output;
  EXPECT_EQ(stale2.exit_code, 2) << stale2.output;
  EXPECT_NE(stale2.output.find("stale_sequence (sequence)"), std::string::npos) << stale2.output;
  ASSERT_EQ(estop.exit_code, 0) << estop.output;
  EXPECT_NE(estop.output.find("\"vehicle_mode\":\"ESTOP\""), std::string::npos) << estop.output;
  // Applied means both latches have it: the controller's mode and the allocator's own.
  EXPECT_NE(estop.output.find("\"allocator_latched\":true"), std::string::npos) << estop.output;
  EXPECT_EQ(arm_in_estop.exit_code, 2) << arm_in_estop.output;
  EXPECT_NE(arm_in_estop.output.find("estop_latched"), std::string::npos) << arm_in_estop.output;
  // The restarted controller took the E-stop up again from the allocator,
  // and the setpoint in use (the first 0.5,0,0; its tool is long gone, so
  // the setpoint topic has no history to give).
  EXPECT_EQ(monitor.exit_code, 0) << monitor.output;
  EXPECT_EQ(stringField(monitor.output, "vehicle_mode"), "ESTOP") << monitor.output;
  const size_t tp = monitor.output.find("\"target\":[");
  ASSERT_NE(tp, std::string::npos) << monitor.output;
  EXPECT_EQ(std::strtod(monitor.output.c_str() + tp + 10, nullptr), 0.5) << monitor.output;
  // Neutral from at most 2 periods after the controller had it, to the end.
  const std::vector<Ev> ev = eventsOf(r.json);
  const Ev* e = find(ev, "failsafe", "estop");
  ASSERT_NE(e, nullptr) << r.json;
  const testing::Csv c = readCsv(r.csv);
  ASSERT_GT(c.rows.size(), 700u);
  const long long k0 = std::llround(e->t / 0.02);
  size_t checked = 0;
  for (size_t i = 0; i < c.rows.size(); ++i) {
    if (c.at(i, "step") < static_cast<double>(k0 + 2)) continue;
    ASSERT_EQ(maxApplied(c, i), 0.0) << "step " << c.at(i, "step") << " after the E-stop at step " << k0;
    ++checked;
  }
  EXPECT_GT(checked, 300u);
  std::printf("E-stop at the controller at step %lld; zero thrust checked on %zu steps after it\n", k0, checked);
}

TEST(Modes, ARefusedArmSaysWhyAndLeavesThrustAtZero) {
  testing::TempDir runs;
  const int d = testing::freeDomain();
  const std::string dom = " --domain " + std::to_string(d);
  testing::CommandResult arm;
  // The vehicle profile starts DISARMED; the DVL and the fix never arrive.
  const SilRun r = sil(runs, "--realtime --duration 8 --config " + testing::sourcePath("deploy/config/vehicle.pbtxt") +
                                 " --inject nav@0" + dom,
                       [&](const std::string& dir) {
                         testing::waitForLog(dir, "holdfast-controller", ": ready");  // start-up under load takes seconds
                         std::this_thread::sleep_for(std::chrono::seconds(2));
                         arm = runCommand(cli() + " arm" + dom);
                       });
  ASSERT_EQ(r.exit_code, 0) << r.report();
  EXPECT_EQ(arm.exit_code, 2) << arm.output;
  EXPECT_NE(arm.output.find("arming_check (navigation)"), std::string::npos) << arm.output;
  EXPECT_EQ(stringField(r.json, "vehicle_mode_final"), "DISARMED");
  ASSERT_NE(find(eventsOf(r.json), "refusal", "arm #"), nullptr) << r.json;
  const testing::Csv c = readCsv(r.csv);
  ASSERT_GT(c.rows.size(), 300u);
  for (size_t i = 0; i < c.rows.size(); ++i) ASSERT_EQ(maxApplied(c, i), 0.0) << "row " << i;
  // The refusal is in the controller's own log.
  std::ifstream log(r.dir + "/holdfast-controller.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("refused: arm #"), std::string::npos) << text.substr(0, 3000);
}

}  // namespace
}  // namespace holdfast
