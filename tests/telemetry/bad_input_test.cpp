// Issue #16: the bad input that hung a command, was written nowhere with
// exit 0, or got a message naming nothing. Each must now give a clear
// message and a non-zero exit within seconds: every command runs under
// `timeout 60`, so a hang fails as exit 124 (no timing is asserted).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "common/telemetry/log_writer.h"
#include "idl/telemetry_convert.h"
#include "tests/support/files.h"
#include "tests/support/process.h"
#include "tests/support/sil_run.h"
#include "tests/support/temp_dir.h"

namespace holdfast {
namespace {

using testing::cli;
using testing::runCommand;
using testing::slurp;

testing::CommandResult run(const std::string& args) { return runCommand("timeout 60 " + cli() + " " + args); }

size_t lineCount(const std::string& path) {
  std::ifstream in(path);
  size_t n = 0;
  for (std::string l; std::getline(in, l);) ++n;
  return n;
}

// A small log as the logger writes it: schema, run (with sasuv6), and one
// vehicle state and thrust command per step given.
std::string writeLog(const testing::TempDir& dir, const std::string& name, const std::vector<long long>& steps,
                     const std::map<std::string, std::string>& extra_channel_types = {},
                     const std::vector<std::pair<int64_t, long long>>& timestamps = {}) {
  telemetry::RunInfo run;
  run.set_run_id("bad-input");
  run.set_mode("sil");
  run.set_config_text(slurp(testing::sourcePath("deploy/config/sasuv6.pbtxt")));
  for (const auto& [c, t] : extra_channel_types) (*run.mutable_channel_types())[c] = t;
  const std::string path = dir.file(name);
  telemetry::LogWriter w(path, 0, run);
  for (size_t i = 0; i < steps.size(); ++i) {
    msg::VehicleState s;
    s.step(steps[i]);
    s.sim_time_s(0.02 * static_cast<double>(steps[i]));
    telemetry::VehicleState ps;
    telemetry::toProto(s, &ps);
    const int64_t ts = i < timestamps.size() ? timestamps[i].first : 1700000000000000LL + 20000LL * static_cast<int64_t>(i);
    w.write("rt/holdfast/vehicle_state", ts, ps.SerializeAsString());
    for (const auto& [c, t] : extra_channel_types) w.write(c, ts, ps.SerializeAsString());
    msg::ThrustCommand cmd;
    cmd.step(steps[i]);
    cmd.thruster_count(6);
    telemetry::ThrustCommand pc;
    telemetry::toProto(cmd, &pc);
    w.write("rt/holdfast/thrust_command", ts + 1, pc.SerializeAsString());
  }
  EXPECT_TRUE(w.close());
  return path;
}

TEST(BadInput, AFifoAsALogOrAsOneOfItsRotationsIsRefusedAtOnce) {
  testing::TempDir dir;
  const std::string fifo = dir.file("fifo.lcm");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  auto r = run("log info " + fifo);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("fifo.lcm': it is a FIFO, not a log file"), std::string::npos) << r.output;
  const std::string log = writeLog(dir, "rot.lcm", {0, 1, 2});
  ASSERT_EQ(::mkfifo(dir.file("rot.1.lcm").c_str(), 0600), 0);
  for (const char* cmd : {"log info ", "log export --jsonl /dev/null ", "log plot ", "replay --into-controller "}) {
    r = run(cmd + log);
    EXPECT_EQ(r.exit_code, 2) << cmd << r.output;
    EXPECT_NE(r.output.find("rot.1.lcm': it is a FIFO"), std::string::npos) << cmd << r.output;
  }
}

TEST(BadInput, AnExportThatCannotBeWrittenFailsNamingTheFile) {
  testing::TempDir dir;
  const std::string log = writeLog(dir, "x.lcm", {0, 1, 2});
  auto r = run("log export " + log + " --jsonl /dev/full");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("holdfast log export: cannot write /dev/full: No space left on device"), std::string::npos)
      << r.output;
  std::filesystem::create_directories(dir.file("a-dir.jsonl"));
  r = run("log export " + log + " --jsonl " + dir.file("a-dir.jsonl"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("a-dir.jsonl: Is a directory"), std::string::npos) << r.output;
  const std::string file = dir.write("a-file", "x");
  r = run("log export " + log + " --csv " + file);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("cannot write " + file), std::string::npos) << r.output;
  // A CSV that cannot be created fails the export, and nothing of it is left half-written.
  const std::string csv = dir.file("csv");
  std::filesystem::create_directories(csv + "/rt_holdfast_thrust_command.csv");
  r = run("log export " + log + " --csv " + csv);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("rt_holdfast_thrust_command.csv: Is a directory"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(csv + "/rt_holdfast_vehicle_state.csv")) << "a file of a failed export";
  for (const auto& e : std::filesystem::directory_iterator(csv)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  }
}

TEST(BadInput, SimCsvToAnUnwritablePathFailsNamingIt) {
  testing::TempDir dir;
  const std::string env = "HOLDFAST_RUNS_DIR=" + dir.file("runs") + " ";
  auto r = runCommand(env + "timeout 60 " + cli() + " sim --duration 1 --controller pd --no-plot --csv /dev/full");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("holdfast sim: cannot write /dev/full: No space left on device"), std::string::npos) << r.output;
  r = runCommand(env + "timeout 60 " + cli() + " sim --duration 1 --controller pd --no-plot --csv " + dir.path().string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("Is a directory"), std::string::npos) << r.output;
}

TEST(BadInput, AStateAtAnAbsurdStepIsOneRowNotTwoBillion) {
  testing::TempDir dir;
  const std::string log = writeLog(dir, "x.lcm", {0, 1, 2, 3, 2147483647LL, 4000000000000LL});
  const auto r = run("log export " + log + " --csv " + dir.file("csv"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(lineCount(dir.file("csv/steps.csv")), 1u + 5u);  // header, steps 0-3 and 2^31 - 1 (the newest is the final state)
}

TEST(BadInput, ChannelsWhoseCsvNamesCollideAreBothExported) {
  testing::TempDir dir;
  const std::string log = writeLog(dir, "x.lcm", {0, 1, 2}, {{"rt_holdfast/vehicle_state", "holdfast.telemetry.VehicleState"},
                                                             {"steps", "holdfast.telemetry.VehicleState"}});
  const auto r = run("log export " + log + " --csv " + dir.file("csv"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(lineCount(dir.file("csv/rt_holdfast_vehicle_state.csv")), 4u);
  EXPECT_EQ(lineCount(dir.file("csv/rt_holdfast_vehicle_state~2.csv")), 4u);
  EXPECT_EQ(lineCount(dir.file("csv/steps~2.csv")), 4u);  // steps.csv is the per-step table
  EXPECT_NE(r.output.find("channel \"rt_holdfast/vehicle_state\" is in rt_holdfast_vehicle_state~2.csv"), std::string::npos)
      << r.output;
}

TEST(BadInput, AbsurdTimestampsAreNotANegativeDuration) {
  testing::TempDir dir;
  const std::string log = writeLog(dir, "x.lcm", {0, 1}, {}, {{-9000000000000000000LL, 0}, {9000000000000000000LL, 1}});
  const auto r = run("log info --json " + log);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_GT(testing::number(r.output, "duration_s"), 0.0) << r.output;
  EXPECT_GE(testing::number(r.output, "implausible_timestamps"), 2.0) << r.output;
  const auto text = run("log info " + log);
  EXPECT_NE(text.output.find("outside 1970..2100"), std::string::npos) << text.output;
}

TEST(BadInput, AConfigWhoseWorkIsTooLargeIsRefusedNamingTheField) {
  testing::TempDir dir;
  std::string cfg = slurp(testing::sourcePath("deploy/config/sasuv6.pbtxt"));
  for (const std::string from : {"sample_period_s: 0.02", "internal_step_s: 0.001"}) {
    const size_t p = cfg.find(from);
    ASSERT_NE(p, std::string::npos) << from;
    cfg.replace(p, from.size(), from.substr(0, from.find(':')) + ": 0.000001");
  }
  const std::string tiny = dir.write("tiny.pbtxt", cfg);
  auto r = run("config check " + tiny);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("scenario[0].duration_s = 60 s: at control.sample_period_s = 1e-06 s this is 60000000 steps"),
            std::string::npos) << r.output;
  r = run("sim --config " + tiny + " --no-plot");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  // TinySolver's dense step and its cubic solve-time model at the largest
  // horizon (the Riccati step's linear model keeps N = 200 inside the limit).
  const std::string dense =
      dir.write("dense.pbtxt", "base: \"sasuv6\"\ncontrol { mpc { solver: \"tiny\" modelled_size_exponent: 3 } }\n");
  r = run("sim --config " + dense + " --horizon 200 --no-plot");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("control.mpc.max_iterations = 20: with horizon 200, one solve can take up to 57.6 s"),
            std::string::npos) << r.output;
  // What config check reports for a usable one.
  r = run("config check --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(testing::number(r.output, "steps"), 3000.0) << r.output;
  EXPECT_GT(testing::number(r.output, "memory_bytes"), 0.0) << r.output;
}

TEST(BadInput, DirectoriesAndChainsOfBasesAreNamed) {
  testing::TempDir dir;
  auto r = run("config check " + dir.path().string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("': it is a directory, not a configuration file"), std::string::npos) << r.output;
  // A base that is a directory.
  std::filesystem::create_directories(dir.file("d.pbtxt"));
  dir.write("uses-dir.pbtxt", "base: \"d\"\n");
  r = run("config check " + dir.file("uses-dir.pbtxt"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("d.pbtxt': it is a directory"), std::string::npos) << r.output;
  // A cycle, with its chain.
  dir.write("a.pbtxt", "base: \"b\"\n");
  dir.write("b.pbtxt", "base: \"a\"\n");
  r = run("config check " + dir.file("a.pbtxt"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("base profiles form a cycle (" + dir.file("a.pbtxt") + " -> " + dir.file("b.pbtxt") + " -> " +
                          dir.file("a.pbtxt") + ")"),
            std::string::npos) << r.output;
  // Too deep is not a cycle.
  for (int i = 0; i < 10; ++i) dir.write("p" + std::to_string(i) + ".pbtxt", "base: \"p" + std::to_string(i + 1) + "\"\n");
  r = run("config check " + dir.file("p0.pbtxt"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("base profiles nested deeper than 8"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("cycle"), std::string::npos) << r.output;
  // A long chain of scenario bases is not a cycle either.
  std::string cfg = slurp(testing::sourcePath("deploy/config/sasuv6.pbtxt"));
  for (int i = 0; i < 20; ++i) cfg += "scenario { name: \"s" + std::to_string(i) + "\" base: \"s" + std::to_string(i + 1) + "\" }\n";
  cfg += "scenario { name: \"s20\" base: \"nominal\" }\n";
  r = run("config check " + dir.write("scenarios.pbtxt", cfg));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("scenario bases nested deeper than 16 (from \"s0\")"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("cycle"), std::string::npos) << r.output;
}

TEST(BadInput, RawBytesAndHugeValuesAreEscapedAndCut) {
  testing::TempDir dir;
  std::string cfg = slurp(testing::sourcePath("deploy/config/sasuv6.pbtxt"));
  const size_t p = cfg.find("controller: \"lbmpc\"");
  ASSERT_NE(p, std::string::npos);
  cfg.replace(p, 19, "controller: \"\\001" + std::string(5000, 'x') + "\"");
  const auto r = run("config check " + dir.write("raw.pbtxt", cfg));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("control.controller = \"\\x01xxx"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("...\" (5001 bytes)"), std::string::npos) << r.output;
  EXPECT_LT(r.output.size(), 600u) << r.output;
  // On the command line too.
  const auto flag = run("sim --bogus $'\\x01'" + std::string(3000, 'y'));
  EXPECT_EQ(flag.exit_code, 2) << flag.output;
  EXPECT_LT(flag.output.size(), 800u) << flag.output;
}

TEST(BadInput, ReplayOfALogWithoutRunMetadataOrThrustCommandsSaysSo) {
  testing::TempDir dir;
  // Events written by hand: one vehicle state and nothing else.
  telemetry::VehicleState ps;
  msg::VehicleState s;
  telemetry::toProto(s, &ps);
  const std::string data = ps.SerializeAsString(), channel = "rt/holdfast/vehicle_state";
  std::string bytes = "\xED\xA1\xDA\x01";
  const auto be = [&bytes](uint64_t v, int n) {
    for (int i = n - 1; i >= 0; --i) bytes += static_cast<char>((v >> (8 * i)) & 0xff);
  };
  be(0, 8);
  be(1700000000000000ULL, 8);
  be(channel.size(), 4);
  be(data.size(), 4);
  bytes += channel + data;
  const std::string log = dir.write("bare.lcm", bytes);
  const auto r = run("replay --into-controller " + log + " --config " + testing::sourcePath("deploy/config/sasuv6.pbtxt"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("has neither run metadata (holdfast.run) nor thrust commands"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace holdfast
