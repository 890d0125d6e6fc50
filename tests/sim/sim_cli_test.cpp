// `holdfast-cli sim` through the real binary: JSON fields, exit codes, files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "tests/support/process.h"
#include "tests/support/temp_dir.h"

namespace holdfast {
namespace {

using testing::binary;
using testing::runCommand;

std::string sim(const testing::TempDir& runs, const std::string& args) {
  return "HOLDFAST_RUNS_DIR=" + runs.path().string() + " " + binary("holdfast-cli") + " sim --no-plot " + args;
}

TEST(SimCli, JsonHasEveryFieldOfTheArchitecture) {
  testing::TempDir runs;
  const auto r = runCommand(sim(runs, "--controller lbmpc --duration 3 --json"), /*merge_stderr=*/false);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_FALSE(r.output.empty());
  EXPECT_EQ(r.output.front(), '{');
  EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << "one JSON object on one line";
  for (const char* k : {"settle_time_s", "final_pos_err_m", "final_att_err_rad", "iae_pos", "iae_att", "iae",
                        "thrust_impulse_ns", "max_abs_u", "solve_ms_p50", "solve_ms_p99", "fallback_count",
                        "deadline_misses", "dropped_messages", "wall_s", "realtime_factor"}) {
    EXPECT_NE(r.output.find(std::string("\"") + k + "\":"), std::string::npos) << k;
  }
  // It wrote the run directory it names.
  const auto pos = r.output.find("\"output_dir\":\"");
  ASSERT_NE(pos, std::string::npos);
  const std::string dir = r.output.substr(pos + 14, r.output.find('"', pos + 14) - pos - 14);
  EXPECT_TRUE(std::filesystem::exists(dir + "/sim.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/summary.json"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/config.pbtxt"));
}

// The summary names the solver the run used: the constrained step on the
// default job's realistic sensors, the penalty step on ideal ones (paper
// E18), none for the PID law.
TEST(SimCli, TheSummaryNamesTheSolverTheRunUsed) {
  testing::TempDir runs;
  const struct {
    const char* args;
    const char* solver;
  } cases[] = {{"--controller lbmpc", "riccati_qp"}, {"--controller lbmpc --sensors ideal", "riccati"}, {"--controller pid", ""}};
  for (const auto& c : cases) {
    const auto j = runCommand(sim(runs, std::string(c.args) + " --duration 1 --json"), false);
    ASSERT_EQ(j.exit_code, 0) << j.output;
    const auto t = runCommand(sim(runs, std::string(c.args) + " --duration 1"), false);
    ASSERT_EQ(t.exit_code, 0) << t.output;
    if (*c.solver == '\0') {
      EXPECT_EQ(j.output.find("\"solver\":"), std::string::npos) << j.output;
      EXPECT_EQ(t.output.find(", solver "), std::string::npos) << t.output;
    } else {
      EXPECT_NE(j.output.find(std::string("\"solver\":\"") + c.solver + "\""), std::string::npos) << c.args << j.output;
      EXPECT_NE(t.output.find(std::string(", solver ") + c.solver + "\n"), std::string::npos) << c.args << t.output;
    }
  }
}

TEST(SimCli, FlagsTakeBothFormsAndNegativeNumbers) {
  testing::TempDir runs;
  const auto r = runCommand(sim(runs, "--controller=pd --duration 1 --initial -1,-2,0.5,0,0,-0.3 --setpoint=0,0,0,0,0,0 --json"),
                            false);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\"controller\":\"pd\""), std::string::npos);
}

TEST(SimCli, BadFlagsExitTwoNamingTheFlag) {
  testing::TempDir runs;
  struct Case {
    const char* args;
    const char* expect;
  } cases[] = {
      {"--controller lqr", "control.controller = \"lqr\": must be one of"},
      {"--initial 1,2,3", "--initial = '1,2,3': expected 6 comma-separated numbers, got 3"},
      {"--initial 1,2,x,0,0,0", "'x' is not a finite number"},
      {"--mass-scale -1", "--mass-scale: scenario[0].mass_scale = -1: must be greater than 0"},
      {"--duration nan", "--duration: 'nan' is not a finite number"},
      // Issue #16: numbers are read whole, in range, decimal, and a run has steps.
      {"--seed 99999999999999999999", "--seed: '99999999999999999999' is out of range for a 64-bit integer"},
      {"--seed ''", "--seed: '' is not a number"},
      {"--seed 0x10", "--seed: '0x10' is not a decimal integer"},
      {"--horizon 5x", "--horizon: '5x' is not a decimal integer"},
      {"--mass-scale 1e999", "--mass-scale: '1e999' is out of range for a double"},
      {"--initial 1e999,0,0,0,0,0", "'1e999' is out of range for a double"},
      {"--duration 0.001", "duration_s = 0.001: is shorter than one control step (control.sample_period_s = 0.02)"},
      {"--duration 1e-310", "is shorter than one control step"},
      {"--scenario storm", "--scenario = 'storm': no such scenario"},
      {"--initial 0,0,0,0,1.5,0", "pitch must stay within +-1.4 rad"},
      {"--frobnicate", "frobnicate"},
  };
  for (const auto& c : cases) {
    const auto r = runCommand(sim(runs, c.args));
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << ": " << r.output;
  }
}

TEST(SimCli, ASeedWithLeadingZerosIsDecimalAndASubnormalIsANumber) {
  testing::TempDir runs;
  // CLI11 alone reads 010 as octal 8.
  const auto a = runCommand(sim(runs, "--duration 0.2 --json --seed 010"), false);
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const auto pos = a.output.find("\"output_dir\":\"");
  ASSERT_NE(pos, std::string::npos) << a.output;
  std::ifstream cfg(a.output.substr(pos + 14, a.output.find('"', pos + 14) - pos - 14) + "/config.pbtxt");
  const std::string text((std::istreambuf_iterator<char>(cfg)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("seed: 10\n"), std::string::npos) << text.substr(0, 2000);
  EXPECT_EQ(text.find("seed: 8\n"), std::string::npos);
  // 1e-310 is subnormal, finite: a valid start position, not "not finite".
  const auto b = runCommand(sim(runs, "--duration 0.2 --initial 1e-310,0,0,0,0,0"));
  EXPECT_EQ(b.exit_code, 0) << b.output;
}

TEST(Cli, AnUnknownSubcommandIsNamedWithTheChoices) {
  for (const char* args : {"config frobnicate", "log frobnicate x.lcm", "frobnicate"}) {
    const auto r = runCommand(binary("holdfast-cli") + " " + args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
    EXPECT_NE(r.output.find("unknown subcommand 'frobnicate' (the subcommands: "), std::string::npos) << args << ": " << r.output;
  }
  const auto r = runCommand(binary("holdfast-cli") + " config frobnicate");
  EXPECT_NE(r.output.find("holdfast config: unknown subcommand"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("check"), std::string::npos) << r.output;
}

// Issue #14: holdfast-cli runs the offline subcommands without loading Fast
// DDS (half its start), and hands the rest to holdfast-cli-dds
// (services/cli/dds_cli.h).
TEST(Cli, TheOfflineCommandsLoadNoFastDdsAndTheRestRunInHoldfastCliDds) {
  const auto needed = [](const std::string& bin) {
    return runCommand("readelf -d " + bin + " | grep NEEDED").output;
  };
  const std::string offline = needed(binary("holdfast-cli")), dds = needed(binary("holdfast-cli-dds"));
  ASSERT_NE(offline.find("libprotobuf"), std::string::npos) << offline;  // readelf ran
  for (const char* lib : {"libfastrtps", "libssl", "libcrypto", "libtinyxml2", "libfoonathan", "libspdlog"}) {
    EXPECT_EQ(offline.find(lib), std::string::npos) << "holdfast-cli needs " << lib << ":\n" << offline;
  }
  EXPECT_NE(dds.find("libfastrtps"), std::string::npos) << dds;

  // Every subcommand is listed, and the DDS ones run.
  const auto help = runCommand(binary("holdfast-cli") + " --help");
  EXPECT_EQ(help.exit_code, 0) << help.output;
  for (const char* word : {"config", "sim", "replay", "sil", "setpoint", "estop", "monitor", "shm"}) {
    EXPECT_NE(help.output.find("\n  " + std::string(word) + " "), std::string::npos) << word << ":\n" << help.output;
  }
  const auto sil = runCommand(binary("holdfast-cli") + " sil --help");
  EXPECT_EQ(sil.exit_code, 0) << sil.output;
  EXPECT_NE(sil.output.find("Usage: holdfast sil"), std::string::npos) << sil.output;
  testing::TempDir dir;
  const auto shm = runCommand(binary("holdfast-cli") + " shm status --json --dir " + dir.path().string(), false);
  EXPECT_EQ(shm.exit_code, 0) << shm.output;
  EXPECT_EQ(shm.output.rfind("{", 0), 0u) << shm.output;

  // Without holdfast-cli-dds beside it, the offline commands still run and
  // the others say what is missing.
  const std::string alone = (dir.path() / "holdfast-cli").string();
  std::filesystem::copy_file(binary("holdfast-cli"), alone);
  std::filesystem::permissions(alone, std::filesystem::perms::owner_all);
  EXPECT_EQ(runCommand(alone + " config --help").exit_code, 0);
  const auto missing = runCommand(alone + " sil --help");
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("holdfast-cli-dds, which could not be started: " + (dir.path() / "holdfast-cli-dds").string() +
                                ": No such file or directory"),
            std::string::npos)
      << missing.output;
}

// Only solver "problem" calls ceres::Solve, so only its module
// (holdfast-ceres-problem.so, common/control/problem_backend.h) loads Ceres's
// sparse solvers' libraries; every executable starts without them (issue #14).
TEST(Cli, OnlyTheCeresProblemModuleLoadsCeresSparseSolversLibraries) {
  const auto needed = [](const std::string& file) {
    return runCommand("readelf -d " + file + " | grep NEEDED").output;
  };
  const char* sparse[] = {"libcholmod", "libcxsparse", "liblapack", "libblas", "libf77blas", "libatlas",
                          "libgfortran", "libmetis", "libgomp"};
  for (const char* exe : {"holdfast-cli", "holdfast-cli-dds", "holdfast-controller", "holdfast-plant"}) {
    const std::string n = needed(binary(exe));
    ASSERT_NE(n.find("libstdc++"), std::string::npos) << exe << ": " << n;  // readelf ran
    for (const char* lib : sparse) EXPECT_EQ(n.find(lib), std::string::npos) << exe << " needs " << lib << ":\n" << n;
  }
  EXPECT_NE(needed(binary("holdfast-ceres-problem.so")).find("libcholmod"), std::string::npos);

  // A configuration with solver "problem" (the profile with that one line).
  testing::TempDir dir;
  std::ifstream in(testing::sourcePath("deploy/config/sasuv6.pbtxt"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const std::string key : {"    solver: \"riccati\"", "    realistic_solver: \"riccati_qp\""}) {
    const auto at = text.find(key + "\n");
    ASSERT_NE(at, std::string::npos) << key;
    text.replace(at, key.size(), key.substr(0, key.find('"')) + "\"problem\"");
  }
  const std::string config = (dir.path() / "problem.pbtxt").string();
  std::ofstream(config) << text;

  // With the module beside it, the sim solves with a ceres::Problem.
  const auto r = runCommand(sim(dir, "--config " + config + " --duration 2 --json"), /*merge_stderr=*/false);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\"solver\":\"problem\""), std::string::npos) << r.output;

  // Without it: the default solver still runs; "problem" names the file it
  // needs and exits 2.
  const std::string alone = (dir.path() / "holdfast-cli").string();
  std::filesystem::copy_file(binary("holdfast-cli"), alone);
  std::filesystem::permissions(alone, std::filesystem::perms::owner_all);
  const std::string runs = "HOLDFAST_RUNS_DIR=" + dir.path().string() + " " + alone + " sim --no-plot --duration 1 ";
  EXPECT_EQ(runCommand(runs).exit_code, 0);
  const auto missing = runCommand(runs + "--config " + config);
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("solver \"problem\""), std::string::npos) << missing.output;
  EXPECT_NE(missing.output.find("needs " + (dir.path() / "holdfast-ceres-problem.so").string() + ", which did not load"),
            std::string::npos)
      << missing.output;
}

TEST(Cli, SilRefusesAStallTimeoutThatIsNotPositive) {
  for (const char* v : {"0", "-1", "nan"}) {
    const auto r = runCommand(binary("holdfast-cli") + " sil --no-plot --duration 1 --stall-timeout " + v);
    EXPECT_EQ(r.exit_code, 2) << v << ": " << r.output;
    EXPECT_NE(r.output.find("--stall-timeout"), std::string::npos) << v << ": " << r.output;
  }
}

TEST(SimCli, PaperProfileWarnsAboutP5AndRuns) {
  testing::TempDir runs;
  const auto r = runCommand(sim(runs, "--profile paper --controller lbmpc --duration 2"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: P-5 fails"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace holdfast
