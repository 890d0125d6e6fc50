#include "common/model/plant.h"

#include <gtest/gtest.h>

#include <limits>

#include "common/model/allocation.h"

namespace holdfast::model {
namespace {

VehicleParams vehicle() {
  VehicleParams p;
  p.inertia << 3.0003, 3.0003, 1.8563, 0.087, 0.087, 0.01553;
  p.linear_drag << 0.7318, 0.7318, 0.3747, 0.001359, 0.001359, 0.006736;
  p.quadratic_drag << 3.006, 3.006, 36.35, 1.2e-5, 1.2e-5, 0.008206;
  p.weight_n = 48.902;
  p.buoyancy_n = 50.406;
  p.cg_m << 0, 0, 0.01115;
  return p;
}

AllocMatrix sasuv6() {
  const double l = 0.211;
  return allocationFromGeometry({{"a", {0, l, 0}, {1, 0, 0}},
                                 {"b", {0, -l, 0}, {1, 0, 0}},
                                 {"c", {0, 0, l}, {0, 1, 0}},
                                 {"d", {0, 0, -l}, {0, 1, 0}},
                                 {"e", {l, 0, 0}, {0, 0, 1}},
                                 {"f", {-l, 0, 0}, {0, 0, 1}}});
}

TEST(Plant, KineticEnergyNeverIncreasesWithoutInputOrRestoringForces) {
  VehicleParams p = vehicle();
  p.restoring_forces = false;
  const Plant plant(p, sasuv6(), {});
  State x = State::Zero();
  x.tail<6>() << 1.2, -0.8, 0.5, 2.0, -1.5, 3.0;  // a tumbling start exercises C(V)
  const ThrustVec u = ThrustVec::Zero(6);
  double e = kineticEnergy(p, x.tail<6>());
  for (int k = 0; k < 3000; ++k) {
    State next;
    ASSERT_EQ(plant.step(x, u, Vec6::Zero(), &next), PlantStatus::kOk);
    const double e_next = kineticEnergy(p, next.tail<6>());
    ASSERT_LE(e_next, e * (1.0 + 1e-12)) << "step " << k;
    x = next;
    e = e_next;
  }
  EXPECT_LT(e, 0.05 * kineticEnergy(p, (Vec6() << 1.2, -0.8, 0.5, 2.0, -1.5, 3.0).finished()));
}

TEST(Plant, WithoutDampingEnergyIsConservedByCoriolis) {
  // C(V) does no work: with D = 0 and g = 0 the only loss is RK4's error.
  VehicleParams p = vehicle();
  p.restoring_forces = false;
  p.linear_drag.setZero();
  p.quadratic_drag.setZero();
  const Plant plant(p, sasuv6(), {});
  State x = State::Zero();
  x.tail<6>() << 0.3, -0.2, 0.1, 0.5, -0.4, 0.6;
  const double e0 = kineticEnergy(p, x.tail<6>());
  for (int k = 0; k < 500; ++k) ASSERT_EQ(plant.step(x, ThrustVec::Zero(6), Vec6::Zero(), &x), PlantStatus::kOk);
  EXPECT_NEAR(kineticEnergy(p, x.tail<6>()), e0, 1e-9 * e0);
}

TEST(Plant, NetBuoyancyMakesItRise) {
  const Plant plant(vehicle(), sasuv6(), {});
  State x = State::Zero();
  for (int k = 0; k < 50; ++k) ASSERT_EQ(plant.step(x, ThrustVec::Zero(6), Vec6::Zero(), &x), PlantStatus::kOk);
  EXPECT_LT(x(2), -0.05);  // z decreased: the vehicle went up (NED)
}

TEST(Plant, InertialCurrentIsRotatedIntoTheBody) {
  VehicleParams p = vehicle();
  p.restoring_forces = false;
  const Plant plant(p, sasuv6(), {});
  State x = State::Zero();
  x(5) = 1.5707963267948966;  // heading east
  Vec6 current = Vec6::Zero();
  current(0) = 2.0;  // pushing north
  for (int k = 0; k < 50; ++k) ASSERT_EQ(plant.step(x, ThrustVec::Zero(6), current, &x), PlantStatus::kOk);
  EXPECT_GT(x(0), 0.05);              // moved north in the inertial frame
  EXPECT_NEAR(x(1), 0.0, 1e-9);
  EXPECT_LT(x(7), -0.05);             // which is the body's port side (negative sway)
}

TEST(Plant, RejectsNonFiniteInputsAndLeavesTheStateAlone) {
  const Plant plant(vehicle(), sasuv6(), {});
  const State x = State::Constant(0.1);
  State next = State::Constant(42.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ThrustVec u = ThrustVec::Zero(6);
  u(3) = nan;
  EXPECT_EQ(plant.step(x, u, Vec6::Zero(), &next), PlantStatus::kNonFiniteThrust);
  Vec6 tau = Vec6::Zero();
  tau(1) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(plant.step(x, ThrustVec::Zero(6), tau, &next), PlantStatus::kNonFiniteDisturbance);
  State bad = x;
  bad(7) = nan;
  EXPECT_EQ(plant.step(bad, ThrustVec::Zero(6), Vec6::Zero(), &next), PlantStatus::kNonFiniteState);
  EXPECT_EQ(plant.step(x, ThrustVec::Zero(5), Vec6::Zero(), &next), PlantStatus::kWrongThrusterCount);
  EXPECT_TRUE((next.array() == 42.0).all());
}

TEST(Plant, SubstepsCoverTheSample) {
  const Plant plant(vehicle(), sasuv6(), {0.02, 0.001});
  EXPECT_EQ(plant.substeps(), 20);
}

}  // namespace
}  // namespace holdfast::model
