#include "common/model/plant.h"

#include <gtest/gtest.h>

#include "tests/support/sasuv6_model.h"

#include <limits>

#include "common/model/allocation.h"

namespace holdfast::model {
namespace {

TEST(Plant, KineticEnergyNeverIncreasesWithoutInputOrRestoringForces) {
  VehicleParams p = testing::sasuv6Vehicle();
  p.restoring_forces = false;
  const Plant plant(p, testing::sasuv6Allocation(), {});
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
  VehicleParams p = testing::sasuv6Vehicle();
  p.restoring_forces = false;
  p.linear_drag.setZero();
  p.quadratic_drag.setZero();
  const Plant plant(p, testing::sasuv6Allocation(), {});
  State x = State::Zero();
  x.tail<6>() << 0.3, -0.2, 0.1, 0.5, -0.4, 0.6;
  const double e0 = kineticEnergy(p, x.tail<6>());
  for (int k = 0; k < 500; ++k) ASSERT_EQ(plant.step(x, ThrustVec::Zero(6), Vec6::Zero(), &x), PlantStatus::kOk);
  EXPECT_NEAR(kineticEnergy(p, x.tail<6>()), e0, 1e-9 * e0);
}

TEST(Plant, NetBuoyancyMakesItRise) {
  const Plant plant(testing::sasuv6Vehicle(), testing::sasuv6Allocation(), {});
  State x = State::Zero();
  for (int k = 0; k < 50; ++k) ASSERT_EQ(plant.step(x, ThrustVec::Zero(6), Vec6::Zero(), &x), PlantStatus::kOk);
  EXPECT_LT(x(2), -0.05);  // z decreased: the vehicle went up (NED)
}

TEST(Plant, InertialCurrentIsRotatedIntoTheBody) {
  VehicleParams p = testing::sasuv6Vehicle();
  p.restoring_forces = false;
  const Plant plant(p, testing::sasuv6Allocation(), {});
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
  const Plant plant(testing::sasuv6Vehicle(), testing::sasuv6Allocation(), {});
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
  const Plant plant(testing::sasuv6Vehicle(), testing::sasuv6Allocation(), {0.02, 0.001});
  EXPECT_EQ(plant.substeps(), 20);
}

}  // namespace
}  // namespace holdfast::model
