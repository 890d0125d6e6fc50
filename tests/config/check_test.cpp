#include "common/config/check.h"

#include <gtest/gtest.h>

#include "tests/support/process.h"

namespace holdfast::config {
namespace {

ConfigCheck check(const std::string& name, const std::string& scenario = "") {
  return checkConfig(loadConfig(holdfast::testing::sourcePath("deploy/config/" + name + ".pbtxt")), scenario);
}

TEST(ConfigCheck, Sasuv6IsUsable) {
  const ConfigCheck r = check("sasuv6");
  EXPECT_EQ(r.rank_s, 6);
  EXPECT_EQ(r.rank_sst, 6);
  EXPECT_TRUE(r.problems.empty());
  EXPECT_NEAR(r.max_axis_force(0), 16.0, 1e-12);
  EXPECT_NEAR(r.max_axis_force(5), 2 * 8 * 0.211, 1e-12);
  // S^+ of three orthogonal pairs: each row has 1/2 and 1/(2l) entries.
  EXPECT_NEAR(r.j_plus, 0.5 + 0.5 / 0.211, 1e-9);
  EXPECT_NEAR(r.tau_max, 8.0 / r.j_plus, 1e-12);
  EXPECT_NEAR(r.g_bar, 1.504, 1e-9);
  EXPECT_GT(r.tau_max, r.g_bar);
  EXPECT_GT(r.min_time_bound_s, 0.0);
  EXPECT_LT(r.lower_bound_turning_s, r.min_time_bound_s);
  EXPECT_NEAR(r.start_error_norm, std::sqrt(75.0 + 1.5707963267948966 * 1.5707963267948966), 1e-12);
}

TEST(ConfigCheck, PaperFailsP5AndReportsTheoremOne) {
  const ConfigCheck r = check("paper");
  EXPECT_EQ(r.rank_s, 5);
  EXPECT_EQ(r.rank_sst, 5);
  ASSERT_FALSE(r.problems.empty());
  EXPECT_NE(r.problems[0].find("P-5 fails"), std::string::npos);
  EXPECT_NEAR(r.max_axis_force(0), 2.64, 0.01);
  EXPECT_NEAR(r.max_axis_force(1), 1.80, 0.01);
  EXPECT_NEAR(r.max_axis_force(2), 1.01, 0.01);
  // Printed gains 8: kp + sqrt2 kd + ki = 8 (2 + sqrt2), far above what tau_max allows.
  EXPECT_NEAR(r.theorem1_lhs, 8 * (2 + std::sqrt(2.0)), 1e-9);
  EXPECT_LT(r.theorem1_margin, 0.0);
  EXPECT_FALSE(r.start_inside_roa);
  EXPECT_EQ(r.g_bar, 0.0);  // restoring forces off as printed
  EXPECT_NEAR(r.g_bar_physical, 1.504, 1e-9);
}

TEST(ConfigCheck, Vectored8SurvivesAnySingleThrusterFailure) {
  const auto loaded = loadConfig(holdfast::testing::sourcePath("deploy/config/vectored8.pbtxt"));
  const Actuators a = actuators(loaded.merged);
  ASSERT_EQ(a.count(), 8);
  EXPECT_EQ(model::analyseAllocation(a.allocation, a.rank_tolerance).rank, 6);
  for (int i = 0; i < 8; ++i) {
    std::vector<bool> healthy(8, true);
    healthy[static_cast<size_t>(i)] = false;
    EXPECT_EQ(model::analyseAllocation(model::withHealth(a.allocation, healthy), a.rank_tolerance).rank, 6)
        << "thruster " << i;
  }
}

TEST(ConfigCheck, Sasuv6LosesOneDegreeOfFreedomPerFailure) {
  const auto loaded = loadConfig(holdfast::testing::sourcePath("deploy/config/sasuv6.pbtxt"));
  const Actuators a = actuators(loaded.merged);
  for (int i = 0; i < 6; ++i) {
    std::vector<bool> healthy(6, true);
    healthy[static_cast<size_t>(i)] = false;
    EXPECT_EQ(model::analyseAllocation(model::withHealth(a.allocation, healthy), a.rank_tolerance).rank, 5);
  }
}

TEST(ConfigCheck, JsonHasTheNamedFields) {
  const std::string j = toJson(check("sasuv6"));
  for (const char* k : {"rank_S", "rank_SST", "singular_values", "max_axis_force", "J_plus", "tau_max",
                        "g_bar", "theorem1_margin", "theorem1_margin_3d", "roa_radius", "start_inside_roa",
                        "min_time_axis_s", "min_time_bound_s", "lower_bound_turning_s"}) {
    EXPECT_NE(j.find(std::string("\"") + k + "\":"), std::string::npos) << k;
  }
  EXPECT_EQ(j.front(), '{');
  EXPECT_EQ(j.back(), '}');
}

}  // namespace
}  // namespace holdfast::config
