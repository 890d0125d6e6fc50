#include "common/model/bounds.h"

#include <gtest/gtest.h>

#include <cmath>

namespace holdfast::model {
namespace {

TEST(MinTime, DoubleIntegratorMatchesClosedForm) {
  // Rest to rest without drag: t = 2 sqrt(d m / F).
  const Axis1D ax{2.0, 3.0, 0.0, 0.0};
  EXPECT_NEAR(minTimeRestToRest(5.0, ax), 2.0 * std::sqrt(5.0 * 3.0 / 2.0), 1e-9);
}

TEST(MinTime, DragSlowsTheAccelerationAndHelpsTheBraking) {
  const Axis1D none{16.0, 3.0003, 0.0, 0.0};
  const Axis1D drag{16.0, 3.0003, 0.7318, 3.006};
  const double t0 = minTimeRestToRest(5.0, none), t1 = minTimeRestToRest(5.0, drag);
  EXPECT_GT(t1, t0);
  // Never faster than moving at terminal speed all the way.
  const double v_term = (-0.7318 + std::sqrt(0.7318 * 0.7318 + 4 * 3.006 * 16.0)) / (2 * 3.006);
  EXPECT_GT(t1, 5.0 / v_term);
}

TEST(MinTime, CrossCheckedAgainstASimulatedBangBang) {
  // Simulate full force until the switch speed the bound implies... instead
  // simulate a bang-bang with a searched switch time and compare.
  const Axis1D ax{16.0, 3.0003, 0.7318, 3.006};
  const double d = 5.0, t_min = minTimeRestToRest(d, ax);
  const auto travel = [&](double t_switch, double* t_stop) {
    double x = 0, v = 0, t = 0;
    const double h = 1e-5;
    while (t < t_switch) {
      v += h * (ax.force - ax.linear_drag * v - ax.quadratic_drag * v * v) / ax.mass;
      x += h * v;
      t += h;
    }
    while (v > 0) {
      v += h * (-ax.force - ax.linear_drag * v - ax.quadratic_drag * v * v) / ax.mass;
      x += h * v;
      t += h;
    }
    *t_stop = t;
    return x;
  };
  double lo = 0, hi = 10, t_stop = 0;
  for (int i = 0; i < 50; ++i) {
    const double mid = 0.5 * (lo + hi);
    (travel(mid, &t_stop) < d ? lo : hi) = mid;
  }
  travel(0.5 * (lo + hi), &t_stop);
  EXPECT_NEAR(t_stop, t_min, 2e-3);
}

TEST(MinTime, NoForceMeansNever) {
  EXPECT_TRUE(std::isinf(minTimeRestToRest(1.0, Axis1D{0.0, 1.0, 0.0, 0.0})));
  EXPECT_EQ(minTimeRestToRest(0.0, Axis1D{0.0, 1.0, 0.0, 0.0}), 0.0);
}

}  // namespace
}  // namespace holdfast::model
