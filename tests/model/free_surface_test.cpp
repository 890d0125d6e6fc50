// The free surface (issue #12, common/model/dynamics.h): buoyancy scales
// with the submerged fraction of a sphere, so a positively buoyant vehicle
// rises and floats at z ~ 0 instead of flying out of the water.
#include <gtest/gtest.h>

#include "tests/support/sasuv6_model.h"

#include <cmath>
#include <cstdio>

#include "common/model/allocation.h"
#include "common/model/dynamics.h"
#include "common/model/plant.h"

namespace holdfast::model {
namespace {

constexpr double kRadius = 0.0975;  // sasuv6's radius_m

TEST(SubmergedFraction, FullDeepEmptyHighHalfAtTheSurfaceAndMonotone) {
  EXPECT_EQ(submergedFraction(10.0, kRadius), 1.0);
  EXPECT_EQ(submergedFraction(kRadius, kRadius), 1.0);
  EXPECT_EQ(submergedFraction(-10.0, kRadius), 0.0);
  EXPECT_EQ(submergedFraction(-kRadius, kRadius), 0.0);
  EXPECT_NEAR(submergedFraction(0.0, kRadius), 0.5, 1e-12);
  // Symmetric about the centre: f(z) + f(-z) = 1.
  EXPECT_NEAR(submergedFraction(0.4 * kRadius, kRadius) + submergedFraction(-0.4 * kRadius, kRadius), 1.0, 1e-12);
  double prev = 0.0;
  for (int i = 0; i <= 2000; ++i) {
    const double z = -2.0 * kRadius + 4.0 * kRadius * i / 2000.0;
    const double f = submergedFraction(z, kRadius);
    ASSERT_GE(f, 0.0) << z;
    ASSERT_LE(f, 1.0) << z;
    ASSERT_GE(f, prev - 1e-15) << "not monotone at z = " << z;
    if (i > 0 && std::abs(z) < 0.99 * kRadius) {
      ASSERT_GT(f, prev) << "flat inside the sphere at z = " << z;
    }
    prev = f;
  }
}

TEST(SubmergedFraction, ScalesTheBuoyancyInTheRestoringForce) {
  VehicleParams p;
  p.weight_n = 48.902;
  p.buoyancy_n = 50.406;
  p.free_surface_radius_m = kRadius;
  Vec6 eta = Vec6::Zero();
  eta(2) = 5.0;
  EXPECT_NEAR(restoringForce(p, eta)(2), -(p.weight_n - p.buoyancy_n), 1e-12);  // deep: net up
  eta(2) = 0.0;
  EXPECT_NEAR(restoringForce(p, eta)(2), -(p.weight_n - 0.5 * p.buoyancy_n), 1e-12);  // half out: net down
  eta(2) = -1.0;
  EXPECT_NEAR(restoringForce(p, eta)(2), -p.weight_n, 1e-12);  // in the air
  p.free_surface_radius_m = 0.0;  // the paper's model: always submerged
  EXPECT_NEAR(restoringForce(p, eta)(2), -(p.weight_n - p.buoyancy_n), 1e-12);
}

// Neutral thrust from 2 m deep for `seconds`.
State drift(const VehicleParams& p, double seconds, double* min_z) {
  const Plant plant(p, testing::sasuv6Allocation(), {});
  State x = State::Zero();
  x(2) = 2.0;
  *min_z = x(2);
  const int steps = static_cast<int>(std::lround(seconds / plant.options().sample_period_s));
  for (int k = 0; k < steps; ++k) {
    State next;
    EXPECT_EQ(plant.step(x, ThrustVec::Zero(6), Vec6::Zero(), &next), PlantStatus::kOk) << "step " << k;
    x = next;
    *min_z = std::min(*min_z, x(2));
  }
  return x;
}

TEST(FreeSurface, APositivelyBuoyantVehicleRisesAndFloats) {
  VehicleParams p = testing::sasuv6Vehicle();
  ASSERT_GT(p.buoyancy_n, p.weight_n);
  p.free_surface_radius_m = kRadius;
  double min_z = 0.0;
  const State x = drift(p, 120.0, &min_z);
  // Where B f(z) = G, by bisection on the monotone f.
  double lo = -kRadius, hi = kRadius;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (p.buoyancy_n * submergedFraction(mid, kRadius) < p.weight_n ? lo : hi) = mid;
  }
  const double z_eq = 0.5 * (lo + hi);
  std::printf("free surface: final z %.5f m (equilibrium %.5f m), w %.2e m/s, highest z %.5f m\n", x(2), z_eq, x(8),
              min_z);
  EXPECT_GT(x(2), -kRadius);
  EXPECT_LT(x(2), kRadius);
  EXPECT_NEAR(x(2), z_eq, 0.005);
  EXPECT_LT(std::abs(x(8)), 1e-3) << "still bobbing";
  EXPECT_GT(min_z, -kRadius) << "jumped clear of the water";
  EXPECT_LT(std::abs(x(3)), 1e-6);  // nothing to roll it
  EXPECT_LT(std::abs(x(4)), 1e-6);
}

TEST(FreeSurface, WithoutItTheVehicleKeepsRising) {
  VehicleParams p = testing::sasuv6Vehicle();
  p.free_surface_radius_m = 0.0;
  double min_z = 0.0;
  const State x = drift(p, 120.0, &min_z);
  EXPECT_LT(x(2), -1.0);
  EXPECT_LT(x(8), -0.05) << "still rising at the end";
}

}  // namespace
}  // namespace holdfast::model
