// The setpoint reference model (common/ops/reference_model.h, issue #12):
// speed and acceleration limits, no overshoot, continuity, yaw the short
// way, a step when disabled, and a preview that leaves the state alone.
#include "common/ops/reference_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "common/model/dynamics.h"

namespace holdfast::ops {
namespace {

using model::Vec6;

constexpr double kDt = 0.02;  // the control period of every shipped profile

ReferenceLimits limits() {
  ReferenceLimits l;
  l.enabled = true;
  l.natural_frequency = Vec6::Constant(0.6);
  l.max_speed = Vec6::Constant(0.4);
  l.max_accel = Vec6::Constant(0.05);
  return l;
}

Vec6 pose(double x, double psi = 0.0) {
  Vec6 p = Vec6::Zero();
  p(0) = x;
  p(5) = psi;
  return p;
}

// The 20 m step, one period at a time, from rest at 0.
struct StepRun {
  std::vector<double> x, v, a;
};
StepRun step20(const ReferenceLimits& l, double seconds) {
  ReferenceModel ref(l, kDt);
  ref.reset(Vec6::Zero());
  const Vec6 target = pose(20.0);
  StepRun r;
  r.x.push_back(0.0);
  r.v.push_back(0.0);
  r.a.push_back(0.0);
  const int steps = static_cast<int>(std::lround(seconds / kDt));
  for (int k = 1; k <= steps; ++k) {
    const Vec6& p = ref.step(target);
    // The other axes have nothing to do.
    for (int i = 1; i < 6; ++i) EXPECT_EQ(p(i), 0.0) << "axis " << i << " step " << k;
    r.x.push_back(p(0));
    r.v.push_back(ref.velocity()(0));
    r.a.push_back(ref.acceleration()(0));
  }
  return r;
}

TEST(ReferenceModel, ALongStepRespectsTheLimitsArrivesAndDoesNotOvershoot) {
  const ReferenceLimits l = limits();
  const StepRun r = step20(l, 200.0);
  constexpr double kSlack = 1e-6;
  const double vmax = l.max_speed(0), amax = l.max_accel(0);
  double max_v = 0.0, max_a = 0.0, max_rate = 0.0, max_x = 0.0, arrived_t = -1.0;
  for (size_t k = 1; k < r.x.size(); ++k) {
    max_v = std::max(max_v, std::abs(r.v[k]));
    max_a = std::max(max_a, std::abs(r.a[k]));
    max_rate = std::max(max_rate, std::abs(r.x[k] - r.x[k - 1]) / kDt);
    max_x = std::max(max_x, r.x[k]);
    if (arrived_t < 0.0 && std::abs(r.x[k] - 20.0) <= 0.01) arrived_t = static_cast<double>(k) * kDt;
  }
  std::printf("20 m step: max speed %.6f m/s, max |pose rate| %.6f m/s, max reported accel %.6f m/s^2, "
              "max x %.6f m, within 0.01 m at %.2f s\n", max_v, max_rate, max_a, max_x, arrived_t);
  EXPECT_LE(max_v, vmax + kSlack) << "reported velocity above the speed limit";
  EXPECT_LE(max_rate, vmax + kSlack) << "the pose moved faster than the speed limit";
  EXPECT_LE(max_a, amax + kSlack) << "reported acceleration above the limit";
  EXPECT_LE(max_x, 20.0 + 0.01) << "overshoot";
  ASSERT_GT(arrived_t, 0.0) << "never within 0.01 m of 20 m; final " << r.x.back();
  // At 0.4 m/s and 0.05 m/s^2 the move takes 20/0.4 + 0.4/0.05 = 58 s; allow for the tail.
  EXPECT_LE(arrived_t, 90.0);
  EXPECT_NEAR(r.x.back(), 20.0, 0.01);
  EXPECT_NEAR(r.v.back(), 0.0, 1e-3);
}

TEST(ReferenceModel, ALongStepHasAContinuousVelocityAndAcceleration) {
  // The velocity changes by at most a_max per period (its actual
  // acceleration is within the limit, not only the reported one), and the
  // acceleration never jumps by more than the limit in one period.
  const ReferenceLimits l = limits();
  const StepRun r = step20(l, 120.0);
  constexpr double kSlack = 1e-6;
  const double amax = l.max_accel(0);
  double max_dv = 0.0, max_da = 0.0;
  size_t worst = 0;
  for (size_t k = 1; k < r.x.size(); ++k) {
    const double dv = std::abs(r.v[k] - r.v[k - 1]);
    if (dv > max_dv) {
      max_dv = dv;
      worst = k;
    }
    max_da = std::max(max_da, std::abs(r.a[k] - r.a[k - 1]));
  }
  std::printf("20 m step: max |dv| per period %.9f m/s (a_max dt %.9f) at t %.2f s (x %.6f m, v %.6f m/s, "
              "reported a %.6f m/s^2), i.e. an acceleration of %.5f m/s^2; max |da| per period %.6f m/s^2\n",
              max_dv, amax * kDt, static_cast<double>(worst) * kDt, r.x[worst], r.v[worst], r.a[worst],
              max_dv / kDt, max_da);
  EXPECT_LE(max_dv, amax * kDt + kSlack) << "the reference velocity jumps at t " << static_cast<double>(worst) * kDt
                                         << " s: its acceleration exceeds the limit there";
  EXPECT_LE(max_da, amax + kSlack) << "the reference acceleration jumps";
}

TEST(ReferenceModel, YawTurnsTheShortWayThroughPi) {
  ReferenceLimits l = limits();
  l.natural_frequency(5) = 0.8;
  l.max_speed(5) = 0.3;
  l.max_accel(5) = 0.1;
  ReferenceModel ref(l, kDt);
  ref.reset(pose(0.0, 3.0));
  const Vec6 target = pose(0.0, -3.0);
  double prev = 3.0, min_abs = 3.0;
  bool wrapped = false;
  for (int k = 1; k <= static_cast<int>(60.0 / kDt); ++k) {
    const double psi = ref.step(target)(5);
    ASSERT_GT(psi, -M_PI - 1e-12);
    ASSERT_LE(psi, M_PI + 1e-12);
    // Increasing (modulo 2 pi): towards +pi, then on from -pi.
    ASSERT_GE(model::wrapAngle(psi - prev), -1e-9) << "turned back at step " << k << ": " << prev << " -> " << psi;
    if (prev > 0.0 && psi < 0.0) wrapped = true;
    min_abs = std::min(min_abs, std::abs(psi));
    prev = psi;
  }
  EXPECT_TRUE(wrapped) << "never passed through pi";
  EXPECT_GT(min_abs, 2.9) << "went the long way, through 0";
  EXPECT_NEAR(model::wrapAngle(ref.pose()(5) - (-3.0)), 0.0, 1e-3) << ref.pose()(5);
}

TEST(ReferenceModel, DisabledIsAStep) {
  ReferenceLimits l = limits();
  l.enabled = false;
  ReferenceModel ref(l, kDt);
  ref.reset(Vec6::Zero());
  Vec6 target;
  target << 20.0, -5.0, 3.0, 0.1, -0.1, 2.0;
  EXPECT_EQ(ref.step(target), target);
  EXPECT_EQ(ref.pose(), target);
  EXPECT_EQ(ref.velocity(), Vec6::Zero());
  std::vector<Vec6> pv;
  ref.preview(pose(1.0), 3, &pv);
  ASSERT_EQ(pv.size(), 3u);
  for (const Vec6& p : pv) EXPECT_EQ(p, pose(1.0));
}

TEST(ReferenceModel, PreviewLeavesTheStateAloneAndIsWhatStepWillDo) {
  ReferenceModel ref(limits(), kDt);
  ref.reset(Vec6::Zero());
  const Vec6 target = pose(20.0, 1.0);
  for (int k = 0; k < 100; ++k) ref.step(target);  // in motion: r, v and a all non-zero
  const Vec6 r0 = ref.pose(), v0 = ref.velocity(), a0 = ref.acceleration();
  ASSERT_GT(v0(0), 0.0);
  std::vector<Vec6> pv;
  constexpr int kStages = 25;
  ref.preview(target, kStages, &pv);
  ASSERT_EQ(pv.size(), static_cast<size_t>(kStages));
  EXPECT_EQ(ref.pose(), r0);
  EXPECT_EQ(ref.velocity(), v0);
  EXPECT_EQ(ref.acceleration(), a0);
  EXPECT_EQ(pv[0], ref.pose()) << "stage 0 is now";
  for (int i = 1; i < kStages; ++i) {
    const Vec6& r = ref.step(target);
    EXPECT_LT((pv[static_cast<size_t>(i)] - r).cwiseAbs().maxCoeff(), 1e-12) << "stage " << i;
  }
}

}  // namespace
}  // namespace holdfast::ops
