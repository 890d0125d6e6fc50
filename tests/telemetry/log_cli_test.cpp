// `holdfast log` and `holdfast replay` on logs the real SIL wrote: what a DP
// engineer does the morning after. Real processes, real files.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "common/telemetry/log_reader.h"
#include "common/telemetry/log_writer.h"
#include "common/telemetry/schema.h"
#include "common/transport/domain.h"
#include "services/cli/log_data.h"
#include "tests/support/process.h"
#include "tests/support/sil_run.h"
#include "tests/support/files.h"
#include "tests/support/temp_dir.h"

namespace holdfast {
namespace {

using testing::cli;
using testing::number;
using testing::runCommand;

using holdfast::testing::slurp;
using holdfast::testing::spit;

size_t lines(const std::string& path) {
  std::ifstream in(path);
  size_t n = 0;
  std::string l;
  while (std::getline(in, l)) ++n;
  return n;
}

// The event count `holdfast log info` prints for a channel (-1: not listed).
long long eventsListed(const std::string& info, const std::string& channel) {
  const size_t p = info.find("  " + channel + " ");
  return p == std::string::npos ? -1 : std::atoll(info.c_str() + p + channel.size() + 3);
}

std::string logOf(const testing::SilRun& r) {
  const size_t p = r.json.find("\"log\":\"");
  return p == std::string::npos ? "" : r.json.substr(p + 7, r.json.find('"', p + 7) - p - 7);
}

// One 10 s lockstep SIL log shared by the tests of this file (written once
// per test process). A failed set-up fails every test with the run's report;
// gtest would print a failure in SetUpTestSuite as "[  SKIPPED ]" (issue #10).
class LogCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    runs_ = new testing::TempDir();
    const testing::SilRun r = testing::sil(*runs_, "--duration 10");
    log_ = logOf(r);
    if (r.exit_code != 0 || !std::filesystem::exists(log_)) {
      setup_error_ = "the fixture's `holdfast sil --duration 10` failed:\n" + r.report();
      return;
    }
    run_id_ = r.json.substr(r.json.find("\"run_id\":\"") + 10, 26);
  }
  static void TearDownTestSuite() { delete runs_; }
  void SetUp() override {
    if (!setup_error_.empty()) FAIL() << setup_error_;
  }
  static testing::TempDir* runs_;
  static std::string log_, run_id_, setup_error_;
};
testing::TempDir* LogCli::runs_ = nullptr;
std::string LogCli::log_, LogCli::run_id_, LogCli::setup_error_;

TEST_F(LogCli, InfoListsChannelsCountsRunAndASoundTail) {
  const auto r = runCommand(cli() + " log info " + log_);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(eventsListed(r.output, "rt/holdfast/vehicle_state"), 501) << r.output;
  EXPECT_EQ(eventsListed(r.output, "rt/holdfast/thrust_command"), 501) << r.output;
  EXPECT_NE(r.output.find(run_id_.substr(0, 20)), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("scenario nominal, controller lbmpc"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("0 dropped"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("integrity:  intact"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("closed by the logger"), std::string::npos) << r.output;
  const auto j = runCommand(cli() + " log info --json " + log_, false);
  ASSERT_EQ(j.exit_code, 0);
  EXPECT_EQ(number(j.output, "logger_dropped"), 0);
  EXPECT_NEAR(number(j.output, "simulated_s"), 10.0, 1e-9);
  EXPECT_NE(j.output.find("\"closed\":true"), std::string::npos) << j.output;
  // The version names the commit the binaries were built from, whatever
  // commit the build directory was configured at (it is taken at every
  // build: services/common/version.cmake).
  const auto head = runCommand("git -C " + testing::sourcePath("") + " describe --always 2>/dev/null", false);
  std::string commit = head.output.substr(0, head.output.find('\n'));
  if (head.exit_code != 0 || commit.empty()) commit = "unknown";  // not a git checkout
  const size_t v = r.output.find(", Holdfast ");
  ASSERT_NE(v, std::string::npos) << r.output;
  const std::string version = r.output.substr(v + 11, r.output.find(')', v) - v - 11);
  EXPECT_EQ(version.substr(version.find('+') + 1, commit.size()), commit) << version;
}

TEST_F(LogCli, ExportWritesEveryEventAsCsvAndJsonLines) {
  testing::TempDir out;
  const auto c = runCommand(cli() + " log export " + log_ + " --csv " + out.file("csv"));
  ASSERT_EQ(c.exit_code, 0) << c.output;
  EXPECT_EQ(lines(out.file("csv/rt_holdfast_vehicle_state.csv")), 502u);  // header + 501
  EXPECT_EQ(lines(out.file("csv/rt_holdfast_controller_status.csv")), 502u);
  EXPECT_EQ(lines(out.file("csv/steps.csv")), 501u);  // header + steps 0..499
  const auto j = runCommand(cli() + " log export " + log_ + " --jsonl " + out.file("all.jsonl"));
  ASSERT_EQ(j.exit_code, 0) << j.output;
  const auto info = runCommand(cli() + " log info --json " + log_, false);
  EXPECT_EQ(static_cast<double>(lines(out.file("all.jsonl"))) + 1, number(info.output, "events"));  // all but the schema
  const std::string first = slurp(out.file("all.jsonl")).substr(0, 400);
  EXPECT_NE(first.find("\"channel\":\"holdfast.run\""), std::string::npos) << first;
}

TEST_F(LogCli, PlotWritesAPng) {
  testing::TempDir out;
  const auto r = runCommand(cli() + " log plot " + log_ + " --out " + out.file("p.png"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(std::filesystem::exists(out.file("p.png")));
  EXPECT_GT(std::filesystem::file_size(out.file("p.png")), 20000u);
  EXPECT_EQ(slurp(out.file("p.png")).substr(1, 3), "PNG");
}

TEST_F(LogCli, ReplayReproducesTheRecordedCommandsExactly) {
  for (const char* jobs : {"", " --jobs 1"}) {
    const auto r = runCommand(cli() + " replay " + log_ + " --into-controller --json" + jobs, false);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(number(r.output, "steps_compared"), 501) << r.output;
    EXPECT_EQ(number(r.output, "max_abs_du"), 0) << r.output;
    EXPECT_EQ(number(r.output, "steps_beyond_tolerance"), 0) << r.output;
    EXPECT_EQ(number(r.output, "law_differences"), 0) << r.output;
    EXPECT_EQ(number(r.output, "max_abs_warm_start_difference"), 0) << r.output;
    EXPECT_EQ(number(r.output, "max_seam_state_difference"), 0) << r.output;
  }
  const auto text = runCommand(cli() + " replay " + log_ + " --into-controller");
  EXPECT_NE(text.output.find("reproduces the recorded commands"), std::string::npos) << text.output;
  EXPECT_EQ(text.output.find("recorded by Holdfast"), std::string::npos) << text.output;  // the same build
  const auto js = runCommand(cli() + " replay " + log_ + " --into-controller --json", false);
  EXPECT_NE(js.output.find("\"same_build\":true"), std::string::npos) << js.output;
}

// What `replay --into-controller` keeps of a log (cli::ControllerLog, issue
// #14) is what the whole messages of a full read hold for the controller:
// every step of every channel, every value.
TEST_F(LogCli, TheControllersReadKeepsWhatTheWholeMessagesHoldForTheController) {
  cli::ReadOptions whole_options;
  whole_options.sensors = false;
  const cli::LogData whole = cli::readLog(log_, whole_options);
  cli::ReadOptions slim_options = whole_options;
  slim_options.controller_only = true;
  slim_options.check_schema = false;
  const cli::LogData slim = cli::readLog(log_, slim_options);
  const cli::ControllerLog expected = cli::ControllerLog::of(*whole.steps);
  const cli::ControllerLog& got = slim.controller;
  EXPECT_TRUE(slim.steps->states().empty() && slim.steps->commands().empty());  // not kept twice
  EXPECT_EQ(slim.events, whole.events);
  EXPECT_EQ(slim.undecodable, 0);
  EXPECT_EQ(slim.thrusters, whole.thrusters);
  EXPECT_EQ(slim.thrusters_from, "the run's configuration");
  EXPECT_EQ(slim.thrusters_from, whole.thrusters_from);
  // The slim read parses the recorded configuration on another thread: the
  // same configuration as the whole read's.
  ASSERT_TRUE(slim.run_config != nullptr);
  ASSERT_TRUE(whole.run_config != nullptr);
  EXPECT_EQ(slim.run_config->merged.SerializeAsString(), whole.run_config->merged.SerializeAsString());
  EXPECT_EQ(got.commands.size(), 501u);
  EXPECT_EQ(got.navigation.size(), 501u);
  const auto samePoses = [](const auto& a, const auto& b) {
    if (a.size() != b.size()) return false;
    for (auto i = a.begin(), j = b.begin(); i != a.end(); ++i, ++j) {
      if (i->first != j->first || i->second.x != j->second.x || i->second.t != j->second.t ||
          i->second.valid != j->second.valid) {
        return false;
      }
    }
    return true;
  };
  EXPECT_TRUE(samePoses(got.states, expected.states));
  EXPECT_TRUE(samePoses(got.navigation, expected.navigation));
  ASSERT_EQ(got.commands.size(), expected.commands.size());
  for (auto i = got.commands.begin(), j = expected.commands.begin(); i != got.commands.end(); ++i, ++j) {
    ASSERT_EQ(i->first, j->first);
    EXPECT_EQ(i->second.thrust, j->second.thrust) << "step " << i->first;
    EXPECT_EQ(i->second.law, j->second.law) << "step " << i->first;
    EXPECT_EQ(i->second.status, j->second.status) << "step " << i->first;
  }
  ASSERT_EQ(got.statuses.size(), expected.statuses.size());
  for (auto i = got.statuses.begin(), j = expected.statuses.begin(); i != got.statuses.end(); ++i, ++j) {
    ASSERT_EQ(i->first, j->first);
    const auto &a = i->second, &b = j->second;
    EXPECT_TRUE(a.status == b.status && a.iterations == b.iterations && a.integral == b.integral &&
                a.disturbance_estimate == b.disturbance_estimate && a.eta_d == b.eta_d && a.warm_start == b.warm_start &&
                a.reference_preview == b.reference_preview)
        << "step " << i->first;
  }
  EXPECT_FALSE(got.statuses.begin()->second.warm_start.empty());
  EXPECT_EQ(got.actuators, expected.actuators);
  EXPECT_EQ(got.healths, expected.healths);
  EXPECT_EQ(got.disturbances, expected.disturbances);
  EXPECT_EQ(got.actuators.size(), 501u);
}

// The navigation filter on the recorded sensor samples gives the recorded
// estimates, and the controller on those estimates the recorded commands.
TEST_F(LogCli, ReplayIntoTheNavigatorReproducesTheEstimatesAndTheCommands) {
  const auto r = runCommand(cli() + " replay " + log_ + " --into-navigator --json", false);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const size_t nav = r.output.find("\"navigator\":{");
  ASSERT_NE(nav, std::string::npos) << r.output;
  const std::string navigator = r.output.substr(nav, r.output.find('}', nav) - nav);
  EXPECT_EQ(number(navigator, "steps_compared"), 501) << r.output;
  EXPECT_EQ(number(navigator, "steps_beyond_tolerance"), 0) << r.output;
  EXPECT_EQ(number(navigator, "max_abs_covariance_difference"), 0) << r.output;
  EXPECT_EQ(number(r.output, "steps_compared"), 501) << r.output;
  EXPECT_EQ(number(r.output, "max_abs_du"), 0) << r.output;
  EXPECT_EQ(number(r.output, "steps_beyond_tolerance"), 0) << r.output;
}

// A log another build wrote: replay names both builds, since a change of the
// solver's arithmetic between them moves commands at rounding level.
TEST_F(LogCli, ReplayNamesTheBuildThatRecordedALogFromAnotherBuild) {
  testing::TempDir out;
  const std::string copy = out.file("older.lcm");
  {
    telemetry::LogReader in(log_);
    telemetry::LogEvent ev;
    std::unique_ptr<telemetry::LogWriter> w;
    while (in.next(&ev)) {
      if (ev.channel == telemetry::kSchemaChannel) continue;  // the writer writes its own
      if (ev.channel == telemetry::kRunChannel) {
        telemetry::RunInfo run;
        ASSERT_TRUE(run.ParseFromString(ev.data));
        run.set_version("0.0.1+0000000");
        w = std::make_unique<telemetry::LogWriter>(copy, 0, run);
        continue;
      }
      ASSERT_TRUE(w) << "no run event before " << ev.channel;
      ASSERT_TRUE(w->write(ev.channel, ev.timestamp_us, ev.data));
    }
    ASSERT_TRUE(w);
    w->close();
  }
  const auto text = runCommand(cli() + " replay " + copy + " --into-controller");
  EXPECT_EQ(text.exit_code, 0) << text.output;  // the same code: the same commands
  EXPECT_NE(text.output.find("recorded by Holdfast 0.0.1+0000000, replayed by "), std::string::npos) << text.output;
  const auto js = runCommand(cli() + " replay " + copy + " --into-controller --json", false);
  EXPECT_NE(js.output.find("\"recorded_build\":\"0.0.1+0000000\""), std::string::npos) << js.output;
  EXPECT_NE(js.output.find("\"same_build\":false"), std::string::npos) << js.output;
}

TEST_F(LogCli, ReplayWithAChangedTuningShowsWhereItActsDifferently) {
  testing::TempDir out;
  std::string cfg = slurp(std::filesystem::path(log_).parent_path() / "config.pbtxt");
  // The weight the run used (sensors realistic: realistic_input_weight, 3), far heavier.
  const std::string key = "realistic_input_weight: 3";
  const size_t p = cfg.find(key);
  ASSERT_NE(p, std::string::npos) << cfg.substr(0, 300);
  cfg.replace(p, key.size(), "realistic_input_weight: 300");
  spit(out.file("heavier.pbtxt"), cfg);
  const std::string log = out.file("copy.lcm");
  std::filesystem::copy_file(log_, log);
  const auto r = runCommand(cli() + " replay " + log + " --into-controller --config " + out.file("heavier.pbtxt") +
                                " --plot --json", false);
  EXPECT_EQ(r.exit_code, 1) << r.output;  // beyond tolerance
  EXPECT_GT(number(r.output, "steps_beyond_tolerance"), 10) << r.output;
  EXPECT_GT(number(r.output, "max_abs_du"), 0.1) << r.output;
  EXPECT_GE(number(r.output, "first_step_beyond_tolerance"), 0) << r.output;
  ASSERT_TRUE(std::filesystem::exists(out.file("copy.replay.png"))) << r.output;
  EXPECT_GT(std::filesystem::file_size(out.file("copy.replay.png")), 10000u);
  // A bad flag or file says which.
  const auto bad = runCommand(cli() + " replay " + log + " --into-controller --config " + out.file("missing.pbtxt"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("missing.pbtxt"), std::string::npos) << bad.output;
  const auto tol = runCommand(cli() + " replay " + log + " --into-controller --tolerance -1");
  EXPECT_EQ(tol.exit_code, 2);
  EXPECT_NE(tol.output.find("--tolerance"), std::string::npos) << tol.output;
}

TEST_F(LogCli, DamagedFilesAreReportedAndReadAsFarAsPossible) {
  testing::TempDir out;
  const std::string bytes = slurp(log_);
  // Truncated: the tail is torn; everything before it still works.
  const std::string cut = out.file("cut.lcm");
  spit(cut, bytes.substr(0, bytes.size() * 2 / 3 + 5));
  auto r = runCommand(cli() + " log info " + cut);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("torn tail"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("was not closed"), std::string::npos) << r.output;
  r = runCommand(cli() + " replay " + cut + " --into-controller");
  EXPECT_EQ(r.exit_code, 0) << r.output;  // what is there replays exactly
  EXPECT_NE(r.output.find("damaged"), std::string::npos) << r.output;
  r = runCommand(cli() + " log export " + cut + " --jsonl " + out.file("cut.jsonl"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  // Overwritten in the middle: skipped and said so.
  std::string mid = bytes;
  for (size_t i = mid.size() / 2; i < mid.size() / 2 + 2000; ++i) mid[i] = 'Z';
  const std::string hole = out.file("hole.lcm");
  spit(hole, mid);
  r = runCommand(cli() + " log info " + hole);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("skipped"), std::string::npos) << r.output;
  r = runCommand(cli() + " log plot " + hole + " --out " + out.file("hole.png"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  // Not a log, empty: nothing readable, exit 1, and say so.
  const std::string text = out.write("notes.lcm", std::string(3000, 'q'));
  const std::string empty = out.write("empty.lcm", "");
  for (const std::string& f : {text, empty}) {
    for (const char* cmd : {" log info ", " log export --jsonl /dev/null ", " replay --into-controller "}) {
      r = runCommand(cli() + cmd + f);
      EXPECT_EQ(r.exit_code, 1) << cmd << f << "\n" << r.output;
      EXPECT_NE(r.output.find("nothing"), std::string::npos) << r.output;
    }
  }
  r = runCommand(cli() + " log info " + out.file("no-such.lcm"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("no-such.lcm"), std::string::npos) << r.output;
  // Without its schema event: still lists channels and counts.
  const size_t second = bytes.find("\xED\xA1\xDA\x01", 4);
  const std::string noschema = out.file("noschema.lcm");
  spit(noschema, bytes.substr(second));
  r = runCommand(cli() + " log info " + noschema);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("schema:     missing"), std::string::npos) << r.output;
  EXPECT_EQ(eventsListed(r.output, "rt/holdfast/vehicle_state"), 501) << r.output;
}

TEST_F(LogCli, ReplayPublishFeedsAControllerProcessOnDds) {
  testing::TempDir out;
  // These processes are not a sil's: the test holds their domain itself.
  const transport::DomainLock lock = transport::DomainLock::reserve(-1);
  ASSERT_TRUE(lock.held());
  const int domain = lock.domain();
  const std::string cfg = (std::filesystem::path(log_).parent_path() / "config.pbtxt").string();
  const std::string common = " --config " + cfg + " --domain " + std::to_string(domain) + " --realtime";
  const std::string newlog = out.file("bench.lcm");
  // A logger and a controller, as on the bench, then the recorded inputs at 2x.
  const std::string start = testing::binary("holdfast-logger") + common + " --out " + newlog + " >" + out.file("l.out") +
                            " 2>&1 & echo $! > " + out.file("l.pid") + "; " + testing::binary("holdfast-controller") +
                            common + " >" + out.file("c.out") + " 2>&1 & echo $! > " + out.file("c.pid");
  ASSERT_EQ(std::system(start.c_str()), 0);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const auto r = runCommand(cli() + " replay " + log_ + " --publish --rate 2 --domain " + std::to_string(domain));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  for (const char* pid : {"c.pid", "l.pid"}) ::kill(std::stoi(slurp(out.file(pid))), SIGINT);
  for (int i = 0; i < 100 && slurp(out.file("l.out")).find("STATS") == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("published 501 states"), std::string::npos) << r.output;
  const auto info = runCommand(cli() + " log info --json " + newlog, false);
  ASSERT_EQ(info.exit_code, 0) << info.output;
  const size_t tc = info.output.find("\"rt/holdfast/thrust_command\"");
  ASSERT_NE(tc, std::string::npos) << info.output;
  // The controller answered the states the replay published. In real time
  // it answers only the newest state, so on a loaded machine some are
  // skipped (478 of 501 seen at 4x with a build running): no timing bound
  // here beyond "most", and never more than were published.
  const double answered = number(info.output, "events", tc);
  std::printf("replay --publish at 2x: the controller answered %.0f of 501 states\n", answered);
  EXPECT_GE(answered, 250) << info.output;
  EXPECT_LE(answered, 501) << info.output;
}

// Deadline misses in a log. A default lockstep run decides them on the
// modelled clock, and replay decides them the same way. A run with
// lockstep_deadline "wall" (and logs from before issue #10) has wall-clock
// misses at some steps and not others: replay applies the recorded fallback
// at those steps, restores the warm start as recorded, reports them, and
// matches every other step exactly.
TEST(LogReplay, RecordedDeadlineMissesAreReplayedAsTheFallbackTheyWere) {
  testing::TempDir runs;
  std::string cfg = slurp(testing::sourcePath("deploy/config/sasuv6.pbtxt"));
  const std::string key = "lockstep_deadline: \"modelled\"";
  ASSERT_NE(cfg.find(key), std::string::npos);
  cfg.replace(cfg.find(key), key.size(), "lockstep_deadline: \"wall\"");
  const std::string config = runs.write("wall.pbtxt", cfg);
  // The log must miss the deadline at some steps and not at others. Which
  // do depends on the machine: on a quiet one every solve of this job beat
  // 0.3 ms (2026-12-24: 0 of 300 misses; 105 at 0.1 ms, 200 at 0.05 ms),
  // on a loaded one many do not. So the deadline is shortened until the
  // run has both; the replay's checks below are the same whichever it is.
  testing::SilRun r;
  double misses = 0.0, steps = 0.0;
  std::string tried;
  for (const char* deadline_ms : {"0.3", "0.15", "0.1", "0.07", "0.05", "0.03", "0.02"}) {
    r = testing::sil(runs, "--config " + config + " --duration 6 --deadline-ms " + deadline_ms);
    ASSERT_EQ(r.exit_code, 0) << r.report();
    misses = number(r.json, "deadline_misses");
    steps = number(r.json, "steps");
    tried += std::string(tried.empty() ? "" : ", ") + deadline_ms + " ms: " + std::to_string(static_cast<int>(misses)) + " of " +
             std::to_string(static_cast<int>(steps));
    if (misses > 0 && misses < steps) break;
  }
  ASSERT_GT(misses, 0) << "no deadline gave both misses and solves in time (" << tried << ")\n" << r.json;
  ASSERT_LT(misses, steps) << "no deadline gave both misses and solves in time (" << tried << ")\n" << r.json;
  std::printf("wall-clock deadline misses: %s\n", tried.c_str());
  const auto rep = runCommand(cli() + " replay " + logOf(r) + " --into-controller --json", false);
  ASSERT_EQ(rep.exit_code, 0) << rep.output;
  // The summary counts steps 0..T-1; the log also holds the command for the
  // final state T.
  EXPECT_NEAR(number(rep.output, "replayed_deadline_fallbacks"), misses, 1) << rep.output;
  EXPECT_EQ(number(rep.output, "warm_starts_restored"), number(rep.output, "replayed_deadline_fallbacks")) << rep.output;
  EXPECT_LT(misses, number(rep.output, "steps_compared")) << "some steps must solve in time";
  EXPECT_EQ(number(rep.output, "max_abs_du"), 0) << rep.output;
  EXPECT_EQ(number(rep.output, "law_differences"), 0) << rep.output;
}

TEST(LogReplay, ModelledDeadlineMissesReplayWithoutFlags) {
  testing::TempDir runs;
  // The default job's constrained step takes 2 to 4 iterations of 45 us on
  // the modelled clock (2 or 3 nearly always: realistic_function_tolerance,
  // issue #14); a 0.08 ms deadline (1.8 iterations) is missed by the longer
  // solves, the same steps in every run (measured: 47 of 150 steps, the
  // first 75 without an estimate yet).
  const testing::SilRun r = testing::sil(runs, "--duration 3 --deadline-ms 0.08");
  ASSERT_EQ(r.exit_code, 0) << r.report();
  EXPECT_GT(number(r.json, "deadline_misses"), 20) << r.json;
  const auto rep = runCommand(cli() + " replay " + logOf(r) + " --into-controller --json", false);
  ASSERT_EQ(rep.exit_code, 0) << rep.output;
  EXPECT_EQ(number(rep.output, "max_abs_du"), 0) << rep.output;
  EXPECT_EQ(number(rep.output, "law_differences"), 0) << rep.output;
  // Replayed on the modelled clock, not forced from the log: a changed
  // deadline changes the replay (here: the missed steps now solve, and differ).
  std::string cfg = slurp(std::filesystem::path(logOf(r)).parent_path() / "config.pbtxt");
  const std::string key = "deadline_s: 8e-05";
  ASSERT_NE(cfg.find(key), std::string::npos) << cfg.substr(0, 200);
  cfg.replace(cfg.find(key), key.size(), "deadline_s: 0.01");
  const std::string changed = runs.write("changed.pbtxt", cfg);
  const auto rep2 = runCommand(cli() + " replay " + logOf(r) + " --into-controller --json --config " + changed, false);
  EXPECT_EQ(rep2.exit_code, 1) << rep2.output;  // beyond tolerance
  EXPECT_GE(number(rep2.output, "law_differences"), number(r.json, "deadline_misses")) << rep2.output;
}

// kill -9 of the logger mid-run: the file is readable up to its last flush
// and `log info` says the tail is torn.
TEST(LogFaults, KilledLoggerLeavesAReadableLogWithATornTail) {
  testing::TempDir runs;
  long long killed_us = 0;
  bool armed = false;
  const testing::SilRun r = testing::sil(runs, "--realtime --duration 5", [&](const std::string& dir) {
    // From the run's own progress, not from its launch: under load the
    // start-up alone took 2.5 s, and a kill at a fixed time found a log of
    // three records (CI, 2026-12-21).
    armed = testing::waitForLog(dir, "holdfast-controller", "mode: ARMED");
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    killed_us = std::chrono::duration_cast<std::chrono::microseconds>(
                    std::chrono::system_clock::now().time_since_epoch()).count();
    ::kill(static_cast<pid_t>(testing::pidOf(dir, "holdfast-logger")), SIGKILL);
  });
  ASSERT_TRUE(armed) << "the controller never armed: " << r.report();
  EXPECT_EQ(r.exit_code, 1) << r.report();  // a process died
  const std::string log = logOf(r);
  const auto info = runCommand(cli() + " log info " + log);
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("tail:       torn"), std::string::npos) << info.output;
  const auto j = runCommand(cli() + " log info --json " + log, false);
  EXPECT_NE(j.output.find("\"closed\":false"), std::string::npos) << j.output;
  const double last_us = number(j.output, "last_event_us");
  const double lost_ms = (static_cast<double>(killed_us) - last_us) * 1e-3;
  std::printf("logger killed: the log ends %.1f ms before the kill (flush period 100 ms)\n", lost_ms);
  // The design bound is one flush period (100 ms); the slack is for a loaded
  // CI machine, where the kill itself can come late.
  EXPECT_LT(lost_ms, 600.0);
  EXPECT_GT(number(j.output, "events"), 100);
  const auto replay = runCommand(cli() + " replay " + log + " --into-controller", false);
  EXPECT_NE(replay.output.find("steps compared"), std::string::npos) << replay.output;
}

}  // namespace
}  // namespace holdfast
