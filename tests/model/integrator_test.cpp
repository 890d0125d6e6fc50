#include "common/model/integrator.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>

namespace holdfast::model {
namespace {

// Damped oscillator x'' + 2 z w x' + w^2 x = 0 with a known solution.
Eigen::Vector2d exact(double t) {
  const double w = 2.0, z = 0.1, wd = w * std::sqrt(1 - z * z);
  const double a = std::exp(-z * w * t);
  const double x = a * std::cos(wd * t);
  const double v = a * (-z * w * std::cos(wd * t) - wd * std::sin(wd * t));
  return {x, v};
}

double errorAt(double h, double t_end) {
  const double w = 2.0, z = 0.1;
  const auto f = [&](const Eigen::Vector2d& s) {
    return Eigen::Vector2d(s(1), -2 * z * w * s(1) - w * w * s(0));
  };
  Eigen::Vector2d s = exact(0.0);
  const int n = static_cast<int>(std::lround(t_end / h));
  for (int i = 0; i < n; ++i) s = rk4Step(f, s, h);
  return (s - exact(t_end)).norm();
}

TEST(Rk4, ConvergesAtFourthOrder) {
  const double e1 = errorAt(0.1, 5.0), e2 = errorAt(0.05, 5.0), e3 = errorAt(0.025, 5.0);
  const double order1 = std::log2(e1 / e2), order2 = std::log2(e2 / e3);
  EXPECT_NEAR(order1, 4.0, 0.15);
  EXPECT_NEAR(order2, 4.0, 0.15);
  EXPECT_LT(e3, 1e-6);
}

}  // namespace
}  // namespace holdfast::model
