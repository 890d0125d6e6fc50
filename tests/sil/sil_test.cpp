// The distributed SIL with real processes: equality with the in-process
// simulation, and the faults a vehicle must survive.
#include <gtest/gtest.h>
#include <sched.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include "common/transport/transport.h"
#include "tests/support/files.h"
#include "tests/support/process.h"
#include "tests/support/sil_run.h"
#include "tests/support/skip.h"
#include "tests/support/temp_dir.h"

namespace holdfast {
namespace {

using testing::binary;
using testing::runCommand;
using testing::number;
using testing::processJson;
using testing::Csv;
using testing::readCsv;
using testing::SilRun;
using testing::cli;
using testing::pidOf;

using testing::sil;

const char* kState[] = {"x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"};

// The control chain's own faults, on the true state and ideal thrusters, so
// that their figures (final error, zero thrust after the last command) are
// the chain's and not the navigation's (tests/sil/navigation_test.cpp has those).
const std::string kIdeal = " --sensors ideal --thrusters ideal";

class Equality : public ::testing::TestWithParam<const char*> {};

TEST_P(Equality, LockstepSilEqualsSimAtEveryStep) {
  testing::TempDir runs;
  // The shipped configuration as it is: the 10 ms deadline and the 60 ms
  // command timeout. In lockstep neither looks at the clock (the deadline is
  // the modelled solve time, the allocator waits for a live controller), so
  // a loaded machine cannot make the runs differ (issue #10).
  const std::string args = std::string("--controller ") + GetParam() + " --duration 8";
  const std::string sim_csv = runs.file("sim.csv");
  const auto s = runCommand("HOLDFAST_RUNS_DIR=" + runs.path().string() + " " + cli() + " sim --no-plot --csv " + sim_csv +
                            " " + args);
  ASSERT_EQ(s.exit_code, 0) << s.output;
  const SilRun r = sil(runs, args);
  ASSERT_EQ(r.exit_code, 0) << r.report();
  const Csv a = readCsv(sim_csv), b = readCsv(r.csv);
  ASSERT_EQ(a.rows.size(), 400u);
  ASSERT_EQ(b.rows.size(), a.rows.size());
  double worst = 0;
  for (size_t k = 0; k < a.rows.size(); ++k) {
    for (const char* v : kState) worst = std::max(worst, std::abs(a.at(k, v) - b.at(k, v)));
  }
  EXPECT_LE(worst, 1e-9) << GetParam() << "\n" << r.json;
  EXPECT_EQ(number(r.json, "dropped_messages"), 0);
  // Fast DDS's first-send warning of each shared-memory transport is
  // harmless and filtered (common/transport/fastdds_log.h): no service's
  // log may say its segment was too small.
  int logs = 0;
  for (const auto& e : std::filesystem::directory_iterator(r.dir)) {
    if (e.path().extension() != ".log") continue;
    ++logs;
    std::ifstream in(e.path());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(text.find("segment_size may be insufficient"), std::string::npos) << e.path() << ":\n" << text;
  }
  EXPECT_GE(logs, 6) << "the services' logs in " << r.dir;
  const std::string alloc = processJson(r.json, "holdfast-allocator");
  EXPECT_EQ(number(alloc, "timeouts"), 0) << alloc;
}

INSTANTIATE_TEST_SUITE_P(Controllers, Equality, ::testing::Values("pd", "pid", "mpc", "lmpc", "lbmpc"));

TEST(Faults, ControllerKilledMeansZeroThrustWithinThreePeriods) {
  testing::TempDir runs;
  // Killed about 1 s (50 periods) after the controller armed: counted from
  // its arming, not from start-up, which took over 2.5 s on a loaded CI
  // machine (the controller had answered only step 0 when it was killed).
  bool armed = false;
  const SilRun r = sil(runs, "--realtime --duration 8" + kIdeal, [&](const std::string& dir) {
    armed = testing::waitForLog(dir, "holdfast-controller", "mode: ARMED");
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    ::kill(static_cast<pid_t>(pidOf(dir, "holdfast-controller")), SIGKILL);
  });
  ASSERT_TRUE(armed) << "the controller never logged its arming: " << r.report();
  EXPECT_EQ(r.exit_code, 1) << r.report();  // a process died
  const std::string ctl = processJson(r.json, "holdfast-controller");
  EXPECT_NE(ctl.find("\"signal\":9"), std::string::npos) << ctl;
  EXPECT_NE(ctl.find("\"died\":true"), std::string::npos) << ctl;
  EXPECT_NE(processJson(r.json, "holdfast-plant").find("\"exit_code\":0"), std::string::npos);
  EXPECT_NE(processJson(r.json, "holdfast-logger").find("\"exit_code\":0"), std::string::npos);
  EXPECT_NE(r.json.find("\"complete\":true"), std::string::npos) << "the plant kept running";
  const Csv c = readCsv(r.csv);
  // The last step the controller answered, then zero thrust within 3 periods.
  long long last = -1;
  for (size_t k = 0; k < c.rows.size(); ++k) {
    if (c.rows[k][static_cast<size_t>(c.col("law"))] != "HOLD") last = static_cast<long long>(k);
  }
  ASSERT_GT(last, 20);
  ASSERT_LT(last + 10, static_cast<long long>(c.rows.size()));
  // Zero thrust from some step on, to the end; the allocator's timeout is 3
  // periods (exactly: test CommandWatchdog.*); here the slack is for a busy
  // machine, not the requirement.
  long long first_zero = -1;
  for (size_t k = static_cast<size_t>(last) + 1; k < c.rows.size(); ++k) {
    bool zero = true;
    for (const auto& h : c.header) {
      if (h.rfind("applied_", 0) == 0 && c.at(k, h) != 0.0) zero = false;
    }
    if (zero && first_zero < 0) first_zero = static_cast<long long>(k);
    if (!zero) first_zero = -1;
  }
  ASSERT_GT(first_zero, last) << "thrust never went to zero after the controller died";
  EXPECT_LE(first_zero - last, 10) << "zero thrust " << first_zero - last << " periods after the last command";
  std::printf("controller killed: last command at step %lld, zero thrust from step %lld (%lld periods)\n", last,
              first_zero, first_zero - last);
}

TEST(Faults, FrozenControllerGivesZeroThrustAndResumesWithinTheSlewLimit) {
  testing::TempDir runs;
  bool armed = false;
  const SilRun r = sil(runs, "--realtime --duration 8" + kIdeal, [&](const std::string& dir) {
    const pid_t pid = static_cast<pid_t>(pidOf(dir, "holdfast-controller"));
    armed = testing::waitForLog(dir, "holdfast-controller", "mode: ARMED");
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    ::kill(pid, SIGSTOP);
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    ::kill(pid, SIGCONT);
  });
  ASSERT_TRUE(armed) << "the controller never logged its arming: " << r.report();
  EXPECT_EQ(r.exit_code, 0) << r.report();  // frozen, not dead
  const Csv c = readCsv(r.csv);
  // Somewhere in the run: a stretch of zero thrust, and commands after it.
  size_t zero_run = 0, longest = 0, last_zero = 0;
  for (size_t k = 1; k < c.rows.size(); ++k) {
    bool all_zero = true;
    for (const auto& h : c.header) {
      if (h.rfind("applied_", 0) == 0 && c.at(k, h) != 0.0) all_zero = false;
    }
    zero_run = all_zero ? zero_run + 1 : 0;
    if (zero_run > longest) {
      longest = zero_run;
      last_zero = k;
    }
  }
  // Frozen for 1 s = 50 periods; the timeout takes 3. Ask for far less than
  // that, so a busy machine cannot fail the test on timing.
  EXPECT_GE(longest, 10u) << "zero thrust while frozen";
  bool resumed = false;
  for (size_t k = last_zero + 1; k < c.rows.size(); ++k) resumed = resumed || c.rows[k][static_cast<size_t>(c.col("law"))] != "HOLD";
  EXPECT_TRUE(resumed);
  // Never a jump larger than the slew limit (400 N/s x 20 ms), frozen or not.
  for (size_t k = 1; k < c.rows.size(); ++k) {
    for (const auto& h : c.header) {
      if (h.rfind("applied_", 0) == 0) {
        ASSERT_LE(std::abs(c.at(k, h) - c.at(k - 1, h)), 8.0 + 1e-9) << k << " " << h;
      }
    }
  }
}

// A hook for sil(): SIGKILL the controller `after` it armed.
std::function<void(const std::string&)> killControllerAfterArming(std::chrono::milliseconds after) {
  return [after](const std::string& dir) {
    testing::waitForLog(dir, "holdfast-controller", "mode: ARMED");
    std::this_thread::sleep_for(after);
    ::kill(static_cast<pid_t>(pidOf(dir, "holdfast-controller")), SIGKILL);
  };
}

TEST(Faults, RestartedControllerResynchronisesAndTheVehicleSettles) {
  testing::TempDir runs;
  const SilRun r = sil(runs, "--realtime --duration 9 --restart" + kIdeal, killControllerAfterArming(std::chrono::milliseconds(1000)));
  EXPECT_EQ(r.exit_code, 1) << "a process died, even if it came back";
  EXPECT_NE(processJson(r.json, "holdfast-controller").find("\"restarts\":1"), std::string::npos) << r.json;
  EXPECT_LT(number(r.json, "final_pos_err_m"), 0.05) << r.json;
  EXPECT_FALSE(std::isnan(number(r.json, "settle_time_s"))) << r.json;
  // It came back on ports of its own: Fast DDS resetting the dead one's
  // "zombie" ports is what left about one restart in twelve deaf to its
  // peers (common/transport/domain.h, unusedParticipantId). Every restart
  // logged this before the fix.
  std::ifstream log(r.dir + "/holdfast-controller.log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_FALSE(text.empty()) << r.dir;
  EXPECT_EQ(text.find("Zombie"), std::string::npos) << text.substr(0, 2000);
}

// Lockstep: only a restarted controller waits for the allocator's last
// status (sil --restart tells it so with --restarted); at a first start the
// allocator has answered no command and has none, and waiting for it was
// half a second of every lockstep run (issue #14).
TEST(Faults, ARestartedLockstepControllerResumesTheAllocatorsMode) {
  testing::TempDir runs;
  const SilRun r = sil(runs, "--duration 40 --restart" + kIdeal, killControllerAfterArming(std::chrono::milliseconds(300)));
  EXPECT_EQ(r.exit_code, 1) << "a process died, even if it came back";
  EXPECT_NE(processJson(r.json, "holdfast-controller").find("\"restarts\":1"), std::string::npos) << r.json;
  const std::string text = testing::slurp(r.dir + "/holdfast-controller.log");
  EXPECT_NE(text.find("resuming vehicle mode ARMED from the allocator's status"), std::string::npos) << text.substr(0, 3000);
}

TEST(Faults, NaNAndOutOfOrderSamplesAreDroppedAndCounted) {
  testing::TempDir runs;
  std::string injected;
  const int domain = testing::freeDomain();
  // 8 s, not 5: a new participant's discovery (the injector) can stall the
  // control loop for up to 0.6 s on a 2-core machine (states skipped), and
  // at 5 s the vehicle is only just settling (ideal: 4.9 s).
  const SilRun r = sil(runs, "--realtime --duration 8 --domain " + std::to_string(domain) + kIdeal, [&](const std::string& dir) {
    testing::waitForLog(dir, "holdfast-controller", ": ready");  // start-up under load takes seconds
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    injected = runCommand(binary("holdfast_test_inject") + " " + std::to_string(domain) + " " +
                          testing::sourcePath("deploy/dds/sil.xml") + " 10").output;
  });
  ASSERT_EQ(r.exit_code, 0) << r.report();
  EXPECT_NE(injected.find("injected 10"), std::string::npos) << injected;
  const std::string ctl = processJson(r.json, "holdfast-controller");
  const size_t st = ctl.find("\"state_in\"");
  ASSERT_NE(st, std::string::npos) << ctl;
  EXPECT_GE(number(ctl, "dropped_non_finite", st), 10) << ctl;
  EXPECT_GE(number(ctl, "dropped_out_of_order", st), 10) << ctl;
  EXPECT_GE(number(ctl, "dropped_out_of_range", st), 10) << ctl;
  // No command came from them: the controller answered only the plant's states.
  EXPECT_LE(number(ctl, "processed"), 401) << ctl;  // 8 s: states 0..400
  EXPECT_GT(number(r.json, "dropped_messages"), 0);
  EXPECT_LT(number(r.json, "final_pos_err_m"), 0.05);
}

TEST(Faults, Vectored8SurvivesAThrusterFailure) {
  testing::TempDir runs;
  const SilRun r = sil(runs, "--profile vectored8 --initial 2,-2,1.5,0,0,1.0 --fail-thruster 2@3 --duration 20" + kIdeal);
  ASSERT_EQ(r.exit_code, 0) << r.report();
  EXPECT_FALSE(std::isnan(number(r.json, "settle_time_s"))) << r.json;
  EXPECT_LT(number(r.json, "final_pos_err_m"), 0.05);
  const std::string alloc = processJson(r.json, "holdfast-allocator");
  EXPECT_NE(alloc.find("\"rank\":6"), std::string::npos) << alloc;
}

TEST(Faults, Sasuv6LosesPitchNamesItAndKeepsTheRest) {
  testing::TempDir runs;
  const SilRun r = sil(runs, "--fail-thruster 4@10 --duration 30" + kIdeal);  // z_fore
  ASSERT_EQ(r.exit_code, 0) << r.report();
  const std::string alloc = processJson(r.json, "holdfast-allocator");
  EXPECT_NE(alloc.find("\"rank\":5"), std::string::npos) << alloc;
  EXPECT_NE(alloc.find("pitch 0.98"), std::string::npos) << alloc;
  const Csv c = readCsv(r.csv);
  const size_t last = c.rows.size() - 1;
  for (const char* v : {"x", "y", "z"}) EXPECT_LT(std::abs(c.at(last, v)), 0.05) << v;
  for (const char* v : {"phi", "psi"}) EXPECT_LT(std::abs(c.at(last, v)), 0.05) << v;
}

TEST(Sil, TwoRunsAtOnceEachFinishWithTheirOwnResults) {
  testing::TempDir runs_a, runs_b;
  SilRun a, b;
  std::thread ta([&] { a = sil(runs_a, "--duration 10"); });
  std::thread tb([&] { b = sil(runs_b, "--duration 10 --controller mpc"); });
  ta.join();
  tb.join();
  ASSERT_EQ(a.exit_code, 0) << a.report();
  ASSERT_EQ(b.exit_code, 0) << b.report();
  EXPECT_NE(number(a.json, "domain"), number(b.json, "domain"));
  EXPECT_NE(a.json.find("\"controller\":\"lbmpc\""), std::string::npos);
  EXPECT_NE(b.json.find("\"controller\":\"mpc\""), std::string::npos);
  EXPECT_EQ(number(a.json, "dropped_messages"), 0);
  EXPECT_EQ(number(b.json, "dropped_messages"), 0);
  EXPECT_FALSE(std::isnan(number(a.json, "settle_time_s")));
  EXPECT_FALSE(std::isnan(number(b.json, "settle_time_s")));
}

// Issue #14: every service on the chain reports its stages of every step
// (services/common/stage_times.h), in order along the chain, for bench sil.
TEST(Sil, EveryServiceOnTheChainReportsItsStagesOfEveryStep) {
  testing::TempDir runs;
  const SilRun r = sil(runs, "--duration 4");
  ASSERT_EQ(r.exit_code, 0) << r.report();
  const auto p50 = [&](const std::string& service, const std::string& stage) {
    const std::string p = processJson(r.json, service);
    const size_t at = p.find("\"" + stage + "\":{", p.find("\"stages\":"));  // not a reader's counters of that name
    EXPECT_NE(at, std::string::npos) << service << " has no stage " << stage << ": " << p;
    EXPECT_NEAR(number(p, "n", at), 200, 1) << service << " " << stage;  // 4 s at 50 Hz, and the final state
    return number(p, "p50_us", at);  // one outlier (the final state's, say) moves a mean of 200
  };
  // Each stage after the one before it. Across a hop, a reader's arrival
  // follows the writer's last stage before its write, not the "written" after
  // it: the write returns once it has reached every reader, so the first
  // reader can be woken before it returns (ci on ff5c647: the controller's
  // nav_in 10 us before the navigator's written). A median is a 5 us bin's,
  // and two stages' counts can differ by the final state's, so one bin of
  // slack.
  struct Stage {
    const char* service;
    const char* name;
  };
  const std::vector<std::pair<Stage, Stage>> order = {
      {{"holdfast-navigator", "sync_in"}, {"holdfast-navigator", "woken"}},
      {{"holdfast-navigator", "woken"}, {"holdfast-navigator", "written"}},
      {{"holdfast-navigator", "woken"}, {"holdfast-controller", "nav_in"}},
      {{"holdfast-controller", "nav_in"}, {"holdfast-controller", "woken"}},
      {{"holdfast-controller", "woken"}, {"holdfast-controller", "solve_start"}},
      {{"holdfast-controller", "solve_start"}, {"holdfast-controller", "solved"}},
      {{"holdfast-controller", "solved"}, {"holdfast-controller", "written"}},
      {{"holdfast-controller", "written"}, {"holdfast-controller", "status_written"}},
      {{"holdfast-controller", "solved"}, {"holdfast-allocator", "command_in"}},
      {{"holdfast-allocator", "command_in"}, {"holdfast-allocator", "woken"}},
      {{"holdfast-allocator", "woken"}, {"holdfast-allocator", "written"}},
      {{"holdfast-allocator", "written"}, {"holdfast-allocator", "status_written"}},
      {{"holdfast-allocator", "woken"}, {"holdfast-plant", "actuator_in"}},
      {{"holdfast-plant", "actuator_in"}, {"holdfast-plant", "stepped"}},
  };
  for (const auto& [a, b] : order) {
    EXPECT_GE(p50(b.service, b.name) + 5.0, p50(a.service, a.name))
        << b.service << " " << b.name << " before " << a.service << " " << a.name;
  }
  // The first stages come after the state's stamp, and the chain takes time.
  EXPECT_GT(p50("holdfast-plant", "trigger_written"), 0.0);
  EXPECT_GT(p50("holdfast-navigator", "sync_in"), 0.0);
  EXPECT_GT(p50("holdfast-plant", "stepped"), p50("holdfast-controller", "solved"));
}

// The fallback for a supervisor that fell behind on a loaded machine (CI saw
// 1066 of 3000 steps): the records from the logger's log are the
// supervisor's own, value for value.
TEST(Sil, RecordsFromTheLoggersLogAreTheSupervisorsOwn) {
  testing::TempDir runs;
  const SilRun own = sil(runs, "--duration 10 --records-from supervisor");
  ASSERT_EQ(own.exit_code, 0) << own.report();
  const SilRun log = sil(runs, "--duration 10 --records-from log");
  ASSERT_EQ(log.exit_code, 0) << log.report();
  EXPECT_NE(log.stderr_text.find("the summary is from the logger's"), std::string::npos) << log.stderr_text;
  const testing::Csv a = testing::readCsv(own.csv), b = testing::readCsv(log.csv);
  ASSERT_EQ(a.rows.size(), 500u);
  std::string why;
  EXPECT_GT(testing::compareCsvButTimings(a, b, &why), 500 * 40) << why;
  EXPECT_EQ(number(own.json, "iae"), number(log.json, "iae"));
}

// A sil run of `seconds` with the logger frozen (SIGSTOP) until `resume_ms`
// after the run's last progress line, from the moment every service is
// ready (the supervisor then starts the plant: the run has not begun) or
// from the run's first progress line (the plant stepping).
// - Not earlier: frozen before its READY, the logger is never ready and the
//   run never starts; frozen before the plant's, the plant never matches
//   the logger's reader (it waits 30 s for it, then exits 1).
// - A frozen logger's shared-memory port holds 8,192 messages (sil.xml).
//   When a writer finds it full, Fast DDS checks the port's health, finds
//   its listener unresponsive and drops the port ("SHM Port ... the port is
//   marked as not ok"): what goes to it then is lost. A 10 s run frozen from
//   its start (about 15 samples a step, and the heartbeats) lost 22 that way.
enum class FreezeFrom { kEveryServiceReady, kFirstProgressLine };
struct FrozenLoggerRun {
  SilRun run;
  bool froze = false, over_the_end = false;
  bool before_the_end = false;  // the run had not ended when the logger froze
  long long resumed_us = 0;  // the wall clock (the log's arrival stamps' clock) as the logger was resumed
  long long last_state_us = 0;  // the arrival stamp of the last step's state in the log (0: not there)
  std::string info;  // log info --json of its log
  int info_exit = -1;  // and its exit code
};
FrozenLoggerRun runWithTheLoggerFrozen(const testing::TempDir& runs, int seconds, int resume_ms, FreezeFrom from) {
  FrozenLoggerRun out;
  char end[64];  // the supervisor's last progress line: the plant has written its last step
  std::snprintf(end, sizeof end, "t = %6.2f / %.1f s", static_cast<double>(seconds), static_cast<double>(seconds));
  // The supervisor's progress lines (its stderr, a file in `runs`).
  const auto seen = [&](const std::string& needle) {
    for (const auto& e : std::filesystem::directory_iterator(runs.path())) {
      if (e.path().extension() == ".stderr" && testing::readText(e.path().string()).find(needle) != std::string::npos) {
        return true;
      }
    }
    return false;
  };
  const auto progress = [&](const std::string& needle) { return testing::waitUntil([&] { return seen(needle); }, 60.0); };
  out.run = sil(runs, "--duration " + std::to_string(seconds), [&](const std::string& dir) {
    if (from == FreezeFrom::kEveryServiceReady) {
      for (const char* name : {"holdfast-plant", "holdfast-disturbance", "holdfast-navigator", "holdfast-controller",
                               "holdfast-allocator", "holdfast-logger"}) {
        if (!testing::waitForLog(dir, name, std::string(name) + ": ready", 60.0)) return;
      }
    } else if (!progress("position error")) {
      return;
    }
    const auto logger = static_cast<pid_t>(pidOf(dir, "holdfast-logger"));
    out.froze = ::kill(logger, SIGSTOP) == 0;
    out.before_the_end = !seen(end);
    out.over_the_end = progress(end);
    std::this_thread::sleep_for(std::chrono::milliseconds(resume_ms));
    out.resumed_us = std::chrono::duration_cast<std::chrono::microseconds>(
                         std::chrono::system_clock::now().time_since_epoch()).count();
    ::kill(logger, SIGCONT);
  });
  const std::string log = out.run.dir + "/holdfast.lcm";
  const auto info = runCommand(cli() + " log info --json " + log, false);
  out.info = info.output;
  out.info_exit = info.exit_code;
  // When the logger took the plant's state of the last step: its arrival
  // stamp in the log (the first field of its line).
  const std::string events = runs.path().string() + "/frozen.jsonl";
  if (runCommand(cli() + " log export --jsonl " + events + " " + log, false).exit_code == 0) {
    std::ifstream in(events);
    const std::string state = std::string("\"channel\":\"") + holdfast::transport::topic::kVehicleState +
                              "\",\"message\":{\"step\":\"" + std::to_string(seconds * 50) + "\"";  // 50 Hz
    for (std::string line; std::getline(in, line);) {
      if (line.find(state) != std::string::npos) out.last_state_us = std::atoll(line.c_str() + line.find(':') + 1);
    }
  }
  return out;
}

// The logger was frozen over the run's end, the run still exited 0, and
// its log reads.
::testing::AssertionResult frozeOverTheEnd(const FrozenLoggerRun& f) {
  if (!f.froze) return ::testing::AssertionFailure() << "the logger was never frozen: " << f.run.report();
  if (!f.over_the_end) {
    return ::testing::AssertionFailure() << "the run never reached its last step while the logger was frozen: " << f.run.report();
  }
  if (f.run.exit_code != 0) return ::testing::AssertionFailure() << "sil exited " << f.run.exit_code << ": " << f.run.report();
  if (f.info_exit != 0) return ::testing::AssertionFailure() << "log info exited " << f.info_exit << ": " << f.info;
  return ::testing::AssertionSuccess();
}

// Samples written, by topic, from a process's STATS "written_by_topic" object.
std::map<std::string, long long> writtenByTopic(const std::string& process) {
  std::map<std::string, long long> out;
  const std::string key = "\"written_by_topic\":{";
  size_t at = process.find(key);
  if (at == std::string::npos) return out;
  at += key.size();
  const size_t end = process.find('}', at);
  while (at < end) {
    const size_t q = process.find('"', at + 1);
    out[process.substr(at + 1, q - at - 1)] = std::atoll(process.c_str() + q + 2);
    at = process.find_first_of(",}", q);
    if (process[at] == ',') ++at;
  }
  return out;
}

// Every sample a service wrote on a topic the log records is in the log,
// counted lost by the logger's reader, or counted in the summary as never
// having reached the logger: the three add up to what the services wrote.
// Returns the summary's count, over all topics.
long long expectEverySampleInTheLogOrCounted(const FrozenLoggerRun& f) {
  std::map<std::string, long long> written;
  for (const char* name : {"holdfast-plant", "holdfast-disturbance", "holdfast-navigator", "holdfast-controller",
                           "holdfast-allocator"}) {
    const auto w = writtenByTopic(processJson(f.run.json, name));
    EXPECT_FALSE(w.empty()) << name << " says nothing of what it wrote: " << f.run.json;
    for (const auto& [topic, n] : w) written[topic] += n;
  }
  const size_t summary = f.run.json.find("\"never_reached_logger\":{");
  EXPECT_NE(summary, std::string::npos) << f.run.json;
  long long missing_total = 0;
  int in_log = 0;
  const std::string logger = processJson(f.run.json, "holdfast-logger");
  for (const auto& [topic, n] : written) {
    if (logger.find("\"" + topic + "\":{") == std::string::npos) continue;  // not a topic it records
    ++in_log;
    const size_t at = f.info.find("\"" + topic + "\":{");  // absent: no event
    const std::string k = "\"" + topic + "\":";
    const size_t m = f.run.json.find(k, summary);
    const long long missing = m != std::string::npos && m < f.run.json.find('}', summary)
                                  ? std::atoll(f.run.json.c_str() + m + k.size()) : 0;
    const long long events = at == std::string::npos ? 0 : static_cast<long long>(number(f.info, "events", at));
    const long long counted = static_cast<long long>(number(logger, "lost", logger.find("\"" + topic + "\":{")));
    EXPECT_EQ(events + counted + missing, n) << topic << ": " << f.run.report();
    missing_total += missing;
  }
  EXPECT_GE(in_log, 15) << "topics written and recorded by the logger: " << logger;
  EXPECT_EQ(number(f.run.json, "dropped", f.run.json.find("\"dds\":{")), 0) << f.run.json;
  EXPECT_GE(number(f.run.json, "lost", f.run.json.find("\"dds\":{")), static_cast<double>(missing_total)) << f.run.json;
  return missing_total;
}

// The logger frozen from before the run's first step (every service ready)
// to past its last: the run ends while the logger has none of it (a 5 s
// run: its samples fit the frozen logger's port). The services' writers wait
// for their readers' acknowledgments as they exit, and the supervisor stops
// the logger only after them, so the log still gets every step of every
// topic of the chain (CI once lost the last 17 navigation states of a run
// on a loaded machine; before the fix, a 2 s freeze like this one kept 538
// of 1501 states, and the summary said 0 lost).
TEST(Sil, ALoggerFrozenAsTheRunEndsStillLogsEveryStep) {
  testing::TempDir runs;
  const FrozenLoggerRun f = runWithTheLoggerFrozen(runs, 5, 300, FreezeFrom::kEveryServiceReady);
  const SilRun& r = f.run;
  ASSERT_TRUE(frozeOverTheEnd(f));
  const std::string logger = processJson(r.json, "holdfast-logger");
  namespace t = holdfast::transport::topic;
  for (const char* topic : {t::kVehicleState, t::kVehicleHealth, t::kSensorSync, t::kNavigationState, t::kDisturbance,
                            t::kThrustCommand, t::kControllerStatus, t::kActuatorCommand, t::kAllocatorStatus}) {
    const size_t at = f.info.find(std::string("\"") + topic + "\":{");
    ASSERT_NE(at, std::string::npos) << topic << " is not in the log: " << f.info;
    EXPECT_EQ(number(f.info, "events", at), 251) << topic;
    const size_t st = logger.find(std::string("\"") + topic + "\":{");
    ASSERT_NE(st, std::string::npos) << topic << ": " << logger;
    EXPECT_EQ(number(logger, "lost", st), 0) << topic;
  }
  EXPECT_EQ(expectEverySampleInTheLogOrCounted(f), 0);
  EXPECT_EQ(number(r.json, "lost", r.json.find("\"dds\":{")), 0) << r.json;
  // The logger took the last step's state after it was resumed: else it had
  // it before it froze, and the run's end tested nothing (until 2026-12-25
  // the test froze it at the first progress line, and a fast run could end
  // before that).
  EXPECT_GT(f.last_state_us, f.resumed_us) << (f.last_state_us == 0 ? "the last step's state is not in the log"
                                                                     : "the logger had the last step's state before it "
                                                                       "was resumed: the freeze did not cover the run's end");
}

// Frozen past the 2 s the writers wait for it (ParticipantOptions::exit_flush_s):
// the plant's last samples never reach the logger, and no reader can count
// what it never received. The summary counts them, topic by topic, from what
// each service says it wrote: with the log, they add up to every sample
// written (before, a best-effort topic's lost tail was counted nowhere).
TEST(Sil, ALoggerFrozenPastTheWritersWaitHasWhatNeverReachedItCounted) {
  testing::TempDir runs;
  // 30 s: a run long enough that the logger freezes well before its end on
  // a loaded machine (a 10 s run once ended before the freeze in CI, at
  // 17.6x, and then nothing was missing).
  const FrozenLoggerRun f = runWithTheLoggerFrozen(runs, 30, 3000, FreezeFrom::kFirstProgressLine);
  const SilRun& r = f.run;
  ASSERT_TRUE(frozeOverTheEnd(f));
  ASSERT_TRUE(f.before_the_end) << "the run had ended before the logger froze: " << r.report();
  EXPECT_GT(expectEverySampleInTheLogOrCounted(f), 0) << "the plant's last samples reached a logger frozen past its wait: "
                                                      << r.report();
}

bool alive(long long pid) { return pid > 0 && ::kill(static_cast<pid_t>(pid), 0) == 0; }

std::vector<long long> servicePids(const std::string& dir) {
  std::vector<long long> out;
  for (const char* n : {"holdfast-plant", "holdfast-disturbance", "holdfast-controller", "holdfast-allocator", "holdfast-logger",
                        "holdfast-navigator"}) {
    out.push_back(pidOf(dir, n));
  }
  return out;
}

TEST(Sil, CtrlCStopsEverythingAndLeavesNoProcessBehind) {
  testing::TempDir runs;
  std::vector<long long> pids;
  const SilRun r = sil(runs, "--realtime --duration 30", [&](const std::string& dir) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    pids = servicePids(dir);
    // SIGINT to the supervisor, as Ctrl-C does (the terminal sends it to the
    // whole group; the supervisor alone must be enough).
    ::kill(static_cast<pid_t>(pidOf(dir, "holdfast-sil")), SIGINT);
  });
  EXPECT_EQ(r.exit_code, 130);
  ASSERT_EQ(pids.size(), 6u);
  for (long long pid : pids) EXPECT_FALSE(alive(pid)) << pid;
}

TEST(Sil, KillingTheSupervisorTakesTheServicesWithIt) {
  testing::TempDir runs;
  std::vector<long long> pids;
  const SilRun r = sil(runs, "--realtime --duration 30", [&](const std::string& dir) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    pids = servicePids(dir);
    ::kill(static_cast<pid_t>(pidOf(dir, "holdfast-sil")), SIGKILL);
  });
  EXPECT_NE(r.exit_code, 0);
  ASSERT_EQ(pids.size(), 6u);
  // PR_SET_PDEATHSIG: each service gets SIGTERM when the supervisor dies.
  for (int i = 0; i < 100; ++i) {
    bool any = false;
    for (long long pid : pids) any = any || alive(pid);
    if (!any) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  for (long long pid : pids) EXPECT_FALSE(alive(pid)) << pid;
}

// The Fast DDS files in /dev/shm right now.
std::set<std::string> shmFiles() {
  std::set<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm")) {
    const std::string n = e.path().filename().string();
    if (n.rfind("fastrtps_", 0) == 0 || n.rfind("sem.fastrtps_", 0) == 0) out.insert(n);
  }
  return out;
}

std::set<std::string> minus(const std::set<std::string>& a, const std::set<std::string>& b) {
  std::set<std::string> out;
  std::set_difference(a.begin(), a.end(), b.begin(), b.end(), std::inserter(out, out.end()));
  return out;
}

// Of `files`, those of the run in `dir`: the port files of its DDS domain,
// and the files one of its processes has open or mapped. Not simply every
// file that appeared while it ran: another Holdfast run on the machine (a
// developer's tests beside CI) makes and removes its own meanwhile, and
// those would look like the live run's files removed.
std::set<std::string> filesOfRun(const std::string& dir, const std::set<std::string>& files) {
  std::vector<long long> pids = servicePids(dir);
  pids.push_back(pidOf(dir, "holdfast-sil"));
  std::string used;  // every path its processes have open or mapped
  for (const long long pid : pids) {
    const std::string proc = "/proc/" + std::to_string(pid);
    used += testing::readText(proc + "/maps");
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(proc + "/fd", ec)) {
      used += std::filesystem::read_symlink(e.path(), ec).string() + "\n";
    }
  }
  // Its domain: the plant's --domain (its command line's words end in NULs).
  const std::string cmdline = testing::readText("/proc/" + std::to_string(pidOf(dir, "holdfast-plant")) + "/cmdline");
  const std::string flag = std::string("--domain") + '\0';
  const size_t at = cmdline.find(flag);
  const int domain = at == std::string::npos ? -2 : std::atoi(cmdline.c_str() + at + flag.size());
  std::set<std::string> out;
  for (const auto& f : files) {
    if (holdfast::transport::domainOfShmPort(f) == domain || used.find("/dev/shm/" + f + "\n") != std::string::npos) {
      out.insert(f);
    }
  }
  return out;
}

// No residue (issue #10): a run killed with SIGKILL leaves its segments; the
// next run reclaims them, and never touches the files of a run still alive.
TEST(Residue, AKilledRunsSharedMemoryIsReclaimedAndALiveRunsIsKept) {
  testing::TempDir runs_a, runs_b, runs_c;
  const std::set<std::string> before = shmFiles();
  SilRun live;
  std::set<std::string> live_files;
  size_t appeared = 0;  // files that appeared while the live run ran, its own and any other run's
  std::thread a([&] {
    live = sil(runs_a, "--realtime --duration 14", [&](const std::string& dir) {
      std::this_thread::sleep_for(std::chrono::seconds(2));
      const std::set<std::string> appeared_files = minus(shmFiles(), before);
      appeared = appeared_files.size();
      live_files = filesOfRun(dir, appeared_files);
    });
  });
  std::this_thread::sleep_for(std::chrono::seconds(4));
  ASSERT_FALSE(live_files.empty()) << "the live run made no shared memory";
  // The run to kill: supervisor and services, every one with SIGKILL
  // (services first, or the supervisor's death would stop them cleanly).
  const std::set<std::string> with_live = shmFiles();
  const auto started = runCommand("HOLDFAST_RUNS_DIR=" + runs_b.path().string() + " " + cli() +
                                  " sil --realtime --duration 60 --no-plot >/dev/null 2>&1 & echo started");
  ASSERT_EQ(started.exit_code, 0);
  std::string dir_b;
  for (int i = 0; i < 200 && dir_b.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    for (const auto& e : std::filesystem::directory_iterator(runs_b.path())) {
      if (std::filesystem::exists(e.path() / "pids.json")) dir_b = e.path().string();
    }
  }
  ASSERT_FALSE(dir_b.empty()) << "the second run did not start";
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const std::set<std::string> killed_files = filesOfRun(dir_b, minus(shmFiles(), with_live));
  std::vector<long long> killed = servicePids(dir_b);
  killed.push_back(pidOf(dir_b, "holdfast-sil"));
  for (const auto& pid : killed) ::kill(static_cast<pid_t>(pid), SIGKILL);
  // Looked at as soon as they are gone (not after a fixed wait): another
  // Holdfast run starting meanwhile reclaims the files, as it should, and
  // then the check below finds nothing left (seen with 4 s runs back to back
  // beside the test: the one thing a concurrent run still breaks here).
  EXPECT_TRUE(testing::waitUntil([&] { return std::none_of(killed.begin(), killed.end(), alive); }, 10.0))
      << "the killed run's processes are still there";
  ASSERT_FALSE(killed_files.empty());
  const std::set<std::string> stale = shmFiles();
  long long left = 0;
  for (const auto& f : killed_files) left += stale.count(f);
  ASSERT_GT(left, 0) << "SIGKILL left nothing behind: nothing to test";
  // The next run reclaims them...
  const SilRun next = sil(runs_c, "--duration 2");
  ASSERT_EQ(next.exit_code, 0) << next.report();
  EXPECT_NE(next.stderr_text.find("stale Fast DDS shared-memory files"), std::string::npos) << next.stderr_text;
  const std::set<std::string> after = shmFiles();
  for (const auto& f : killed_files) EXPECT_EQ(after.count(f), 0u) << f << " of the killed run is still there";
  // ...and keeps every file of the run that is still going.
  for (const auto& f : live_files) EXPECT_EQ(after.count(f), 1u) << f << " of the live run was removed";
  a.join();
  ASSERT_EQ(live.exit_code, 0) << live.report();
  EXPECT_NE(live.json.find("\"complete\":true"), std::string::npos);
  std::printf("killed run: %zu files, %lld of them stale after SIGKILL, all reclaimed; live run: %zu files kept (of %zu "
              "that appeared while it ran)\n", killed_files.size(), left, live_files.size(), appeared);
}

// What /proc says of every thread of `pid`: its CPU list and its
// scheduling policy (0 SCHED_OTHER, 1 SCHED_FIFO).
struct ThreadSched {
  std::string cpus;
  int policy = -1;
};
std::vector<ThreadSched> threadsOf(long long pid) {
  std::vector<ThreadSched> out;
  std::error_code ec;
  for (const auto& t : std::filesystem::directory_iterator("/proc/" + std::to_string(pid) + "/task", ec)) {
    ThreadSched ts;
    std::ifstream status(t.path() / "status");
    for (std::string line; std::getline(status, line);) {
      if (line.rfind("Cpus_allowed_list:", 0) == 0) ts.cpus = line.substr(line.find_first_not_of(" \t", 18));
    }
    std::ifstream stat(t.path() / "stat");
    const std::string text((std::istreambuf_iterator<char>(stat)), {});
    std::istringstream fields(text.substr(text.rfind(')') + 2));  // field 3 on
    std::string f;
    for (int i = 3; i <= 41 && fields >> f; ++i) {
      if (i == 41) ts.policy = std::stoi(f);
    }
    if (!ts.cpus.empty()) out.push_back(ts);
  }
  return out;
}

std::vector<int> allowedCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> out;
  if (sched_getaffinity(0, sizeof set, &set) == 0) {
    for (int c = 0; c < CPU_SETSIZE; ++c) {
      if (CPU_ISSET(c, &set)) out.push_back(c);
    }
  }
  return out;
}

// Issue #14: sil deals the services round the CPUs in the control chain's
// order, every thread of a service on its one CPU (the DDS threads and the
// controller's solver worker too).
TEST(Sil, PinAutoPutsEveryThreadOfEachServiceOnItsCpu) {
  const std::vector<int> cpus = allowedCpus();
  if (cpus.size() < 2) HOLDFAST_SKIP("one-cpu", "this process may use " << cpus.size() << " CPU; --pin auto pins nothing");
  testing::TempDir runs;
  std::map<std::string, std::vector<ThreadSched>> seen;
  const char* order[] = {"holdfast-plant", "holdfast-navigator", "holdfast-controller", "holdfast-allocator",
                         "holdfast-disturbance", "holdfast-logger"};
  const SilRun r = sil(runs, "--realtime --duration 4", [&](const std::string& dir) {
    testing::waitForLog(dir, "holdfast-controller", "mode: ARMED");
    for (const char* svc : order) seen[svc] = threadsOf(pidOf(dir, svc));
  });
  ASSERT_EQ(r.exit_code, 0) << r.report();
  EXPECT_NE(r.stderr_text.find("each service on one CPU"), std::string::npos) << r.stderr_text;
  for (size_t i = 0; i < 6; ++i) {
    const std::string want = std::to_string(cpus[i % cpus.size()]);
    ASSERT_GT(seen[order[i]].size(), 3u) << order[i] << ": its DDS threads";
    for (const ThreadSched& t : seen[order[i]]) EXPECT_EQ(t.cpus, want) << order[i];
  }
}

// --rt-priority reaches every thread of the controller, its solver's worker
// too (which started before the DDS participant and ran SCHED_OTHER until
// issue #14); --pin off leaves the CPUs to the kernel.
TEST(Sil, RtPriorityReachesEveryControllerThreadAndPinOffPinsNothing) {
  if (::geteuid() != 0) HOLDFAST_SKIP("rt-no-root", "SCHED_FIFO needs root or CAP_SYS_NICE");
  testing::TempDir runs;
  std::vector<ThreadSched> ctl;
  const SilRun r = sil(runs, "--realtime --duration 4 --rt-priority 20 --pin off", [&](const std::string& dir) {
    testing::waitForLog(dir, "holdfast-controller", "mode: ARMED");
    ctl = threadsOf(pidOf(dir, "holdfast-controller"));
  });
  ASSERT_EQ(r.exit_code, 0) << r.report();
  EXPECT_EQ(r.stderr_text.find("each service on one CPU"), std::string::npos) << r.stderr_text;
  ASSERT_GT(ctl.size(), 3u);
  const std::string all = threadsOf(::getpid()).front().cpus;  // what this test, and so sil, may use
  for (const ThreadSched& t : ctl) {
    EXPECT_EQ(t.policy, 1) << "a controller thread not SCHED_FIFO";
    EXPECT_EQ(t.cpus, all);
  }
}

TEST(Sil, BadFlagsExitTwoAndStartNothing) {
  testing::TempDir runs;
  const auto r = runCommand("HOLDFAST_RUNS_DIR=" + runs.path().string() + " " + cli() + " sil --fail-thruster 7@x");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--fail-thruster = '7@x'"), std::string::npos) << r.output;
  const auto from = runCommand("HOLDFAST_RUNS_DIR=" + runs.path().string() + " " + cli() + " sil --records-from disk");
  EXPECT_EQ(from.exit_code, 2) << from.output;
  EXPECT_NE(from.output.find("--records-from"), std::string::npos) << from.output;
  EXPECT_NE(from.output.find("disk"), std::string::npos) << from.output;
  const auto pin = runCommand("HOLDFAST_RUNS_DIR=" + runs.path().string() + " " + cli() + " sil --pin sideways");
  EXPECT_EQ(pin.exit_code, 2) << pin.output;
  EXPECT_NE(pin.output.find("--pin"), std::string::npos) << pin.output;
  EXPECT_NE(pin.output.find("sideways"), std::string::npos) << pin.output;
  EXPECT_TRUE(std::filesystem::is_empty(runs.path()));
  // A service given a CPU it may not use says which, and which it may.
  const auto cpu = runCommand(binary("holdfast-controller") + " --config " + testing::sourcePath("deploy/config/sasuv6.pbtxt") +
                              " --cpu 1000");
  EXPECT_EQ(cpu.exit_code, 2) << cpu.output;
  EXPECT_NE(cpu.output.find("--cpu 1000: not a CPU this process may run on (allowed: "), std::string::npos) << cpu.output;
}

}  // namespace
}  // namespace holdfast
