// `holdfast-cli config check` through the real binary: exit codes and messages.
#include <gtest/gtest.h>

#include "tests/support/process.h"
#include "tests/support/temp_dir.h"

namespace holdfast {
namespace {

using testing::binary;
using testing::runCommand;
using testing::sourcePath;

std::string cli() { return binary("holdfast-cli"); }

TEST(ConfigCheckCli, Sasuv6ExitsZeroWithRankSix) {
  const auto r = runCommand(cli() + " config check " + sourcePath("deploy/config/sasuv6.pbtxt"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("rank S = 6"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("min_time_bound_s"), std::string::npos) << r.output;
}

TEST(ConfigCheckCli, PaperExitsOneNamingP5) {
  const auto r = runCommand(cli() + " config check " + sourcePath("deploy/config/paper.pbtxt"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("rank S = 5"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("P-5 fails"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Theorem 1 (31)"), std::string::npos) << r.output;
}

TEST(ConfigCheckCli, JsonIsOneObject) {
  const auto r = runCommand(cli() + " config check --json " + sourcePath("deploy/config/paper.pbtxt"),
                            /*merge_stderr=*/false);
  EXPECT_EQ(r.exit_code, 1);
  ASSERT_FALSE(r.output.empty());
  EXPECT_EQ(r.output.front(), '{');
  EXPECT_NE(r.output.find("\"rank_S\":5"), std::string::npos) << r.output;
}

struct BadCase {
  const char* name;
  const char* body;
  const char* expect;  // in the message, after "<file>:"
};

TEST(ConfigCheckCli, EveryKindOfBadConfigExitsTwoWithItsMessage) {
  const BadCase cases[] = {
      {"unknown field", "vehicle { colour: 3 }\n", ":2:17: Message type \"holdfast.config.Vehicle\" has no field named \"colour\""},
      {"wrong length", "vehicle { inertia: [1, 2] }\n", ":2: vehicle.inertia: has 2 values, expected 6"},
      {"non-finite", "vehicle { mass_kg: inf }\n", ":2: vehicle.mass_kg = inf: must be a finite number"},
      {"out of range", "actuation { max_thrust_n: -8 }\n", ":2: actuation.max_thrust_n = -8: must be greater than 0"},
      {"bad choice", "control { mpc { derivatives: \"symbolic\" } }\n",
       ":2: control.mpc.derivatives = \"symbolic\": must be one of autodiff|analytic"},
  };
  for (const auto& c : cases) {
    testing::TempDir dir;
    dir.write("sasuv6.pbtxt", testing::readText(sourcePath("deploy/config/sasuv6.pbtxt")));
    const std::string path = dir.write("bad.pbtxt", std::string("base: \"sasuv6\"\n") + c.body);
    const auto r = runCommand(cli() + " config check " + path);
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(path + c.expect), std::string::npos) << c.name << ": " << r.output;
  }
  const auto missing = runCommand(cli() + " config check /nonexistent/x.pbtxt");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("cannot read config file '/nonexistent/x.pbtxt'"), std::string::npos);
}

TEST(ConfigCheckCli, UnknownFlagExitsTwo) {
  const auto r = runCommand(cli() + " config check --frobnicate");
  EXPECT_EQ(r.exit_code, 2) << r.output;
}

}  // namespace
}  // namespace holdfast
