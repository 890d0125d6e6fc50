// DDS Security on one machine: the access table in deploy/security/make-pki
// against the topics the code uses, and a secured lockstep run in which every
// service speaks under its own identity. The two-host rig (SplitTest.secure)
// tests the link and the refusals; these tests catch a topic added to the
// code and not to the table within seconds, where the rig takes minutes and
// only says "the monitor never saw the vehicle".
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "tests/support/process.h"
#include "tests/support/sil_run.h"
#include "tests/support/temp_dir.h"

namespace holdfast {
namespace {

using testing::number;
using testing::processJson;
using testing::runCommand;
using testing::sourcePath;

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Security, EveryTopicTheCodeUsesIsInTheAccessTable) {
  const std::string header = readFile(sourcePath("common/transport/transport.h"));
  std::set<std::string> code;
  const std::regex topic("\"rt/holdfast/([a-z_]+)\"");
  for (auto it = std::sregex_iterator(header.begin(), header.end(), topic); it != std::sregex_iterator(); ++it) {
    code.insert((*it)[1]);
  }
  ASSERT_GE(code.size(), 15u) << "topics found in common/transport/transport.h";
  const std::string pki = readFile(sourcePath("deploy/security/make-pki"));
  std::smatch m;
  ASSERT_TRUE(std::regex_search(pki, m, std::regex("readonly ALL_TOPICS=\"([^\"]*)\""))) << "ALL_TOPICS in make-pki";
  std::set<std::string> table;
  std::stringstream ss(m[1].str());
  for (std::string t; ss >> t;) table.insert(t);
  for (const auto& t : code) EXPECT_TRUE(table.count(t)) << "rt/holdfast/" << t << " is not in make-pki's ALL_TOPICS";
  for (const auto& t : table) EXPECT_TRUE(code.count(t)) << t << " in make-pki is not a topic in transport.h";
}

// Both sensor suites: with "realistic" the navigator reads the sensor topics,
// with "ideal" it passes the plant's state through.
class SecuredSil : public ::testing::TestWithParam<const char*> {};

TEST_P(SecuredSil, EveryServiceRunsUnderItsOwnIdentityAndTheLoopCloses) {
  testing::TempDir dir;
  const auto pki = runCommand(sourcePath("deploy/security/make-pki") + " " + dir.file("pki") + " 2>&1");
  ASSERT_EQ(pki.exit_code, 0) << pki.output;
  // Up to three attempts. Under DDS Security on one host a pair of
  // participants sometimes never matches (measured: 1 run in 10-12 here,
  // with the services' "no writer of ... matched within 30 s"; without
  // security never; deploy/README.md, known limits). A wrong access table
  // fails every attempt (and EveryTopicTheCodeUsesIsInTheAccessTable).
  testing::SilRun r;
  std::string failures;
  for (int attempt = 1; attempt <= 3; ++attempt) {
    r = testing::sil(dir, "--duration 4 --secure " + dir.file("pki") + " --sensors " + GetParam() + " --thrusters ideal");
    if (r.exit_code == 0) break;
    failures += "attempt " + std::to_string(attempt) + ": " + r.stderr_text + "\n";
  }
  if (!failures.empty()) std::fprintf(stderr, "secured sil: failed attempts before the last:\n%s", failures.c_str());
  ASSERT_EQ(r.exit_code, 0) << failures << r.report();
  EXPECT_EQ(number(r.json, "steps"), 200) << r.json;
  // Every step was answered by the controller and applied by the allocator.
  EXPECT_GE(number(processJson(r.json, "holdfast-controller"), "processed"), 199) << r.json;
  EXPECT_GE(number(processJson(r.json, "holdfast-allocator"), "commands"), 199) << r.json;
  EXPECT_GE(number(processJson(r.json, "holdfast-navigator"), "published"), 199) << r.json;
  // And the vehicle moved towards the setpoint (8.66 m away at the start).
  EXPECT_LT(number(r.json, "final_pos_err_m"), 8.0) << r.json;
}

INSTANTIATE_TEST_SUITE_P(Suites, SecuredSil, ::testing::Values("realistic", "ideal"),
                         [](const auto& info) { return std::string(info.param); });

}  // namespace
}  // namespace holdfast
