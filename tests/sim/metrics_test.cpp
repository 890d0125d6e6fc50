#include "common/sim/metrics.h"

#include <gtest/gtest.h>

namespace holdfast::sim {
namespace {

std::vector<StepRecord> ramp(const std::vector<double>& x) {
  std::vector<StepRecord> out;
  for (size_t k = 0; k < x.size(); ++k) {
    StepRecord r;
    r.step = static_cast<long long>(k);
    r.t = 0.5 * static_cast<double>(k);
    r.x(0) = x[k];
    r.u_cmd = ThrustVec::Constant(2, 1.0);
    r.u_applied = ThrustVec::Constant(2, 1.0);
    out.push_back(r);
  }
  return out;
}

TEST(Metrics, SettlingIsTheFirstTimeAfterWhichTheErrorStaysInside) {
  // Inside at t = 1.0, out again at 1.5, inside for good from 2.0.
  const auto steps = ramp({1.0, 0.5, 0.01, 0.2, 0.02, 0.01});
  State end = State::Zero();
  end(0) = 0.001;
  const Metrics m = computeMetrics(steps, end, 0.5, Tolerances{}, 1.0);
  ASSERT_TRUE(m.settle_time_s.has_value());
  EXPECT_DOUBLE_EQ(*m.settle_time_s, 2.0);
  EXPECT_DOUBLE_EQ(m.iae_pos, 0.5 * (1.0 + 0.5 + 0.01 + 0.2 + 0.02 + 0.01));
  EXPECT_DOUBLE_EQ(m.thrust_impulse_ns, 6 * 2 * 1.0 * 0.5);
  EXPECT_DOUBLE_EQ(m.realtime_factor, 3.0);
}

TEST(Metrics, NeverSettledWhenTheEndIsOutside) {
  const auto steps = ramp({1.0, 0.01, 0.01});
  State end = State::Zero();
  end(0) = 0.3;
  EXPECT_FALSE(computeMetrics(steps, end, 0.5, Tolerances{}, 1.0).settle_time_s.has_value());
}

TEST(Metrics, AnglesAreWrapped) {
  auto steps = ramp({0.0, 0.0});
  for (auto& s : steps) s.x(5) = 2 * 3.14159265358979 + 0.01;  // 0.01 rad, wrapped
  const Metrics m = computeMetrics(steps, steps.back().x, 0.5, Tolerances{}, 1.0);
  EXPECT_NEAR(m.iae_att, 2 * 0.5 * 0.01, 1e-6);
  EXPECT_TRUE(m.settle_time_s.has_value());
}

TEST(Metrics, PercentileIsNearestRank) {
  std::vector<double> v;
  for (int i = 1; i <= 100; ++i) v.push_back(i);
  EXPECT_EQ(percentile(v, 50), 50);
  EXPECT_EQ(percentile(v, 99), 99);
  EXPECT_EQ(percentile({3.0}, 99), 3.0);
}

}  // namespace
}  // namespace holdfast::sim
