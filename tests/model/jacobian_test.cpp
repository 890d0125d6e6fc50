#include "common/model/jacobian.h"

#include <gtest/gtest.h>

#include "tests/support/sasuv6_model.h"

#include <random>

#include "common/model/allocation.h"

namespace holdfast::model {
namespace {

VehicleParams vehicle(Kinematics k) {
  VehicleParams p = testing::sasuv6Vehicle();
  p.cg_m << 0.003, -0.002, 0.01115;
  p.cb_m << 0.001, 0.0, -0.002;
  p.kinematics = k;
  return p;
}

State randomState(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> pos(-5, 5), ang(-1.2, 1.2), vel(0.05, 1.0), sign(-1, 1);
  State x;
  for (int i = 0; i < 3; ++i) x(i) = pos(rng);
  for (int i = 3; i < 6; ++i) x(i) = ang(rng);
  for (int i = 6; i < 12; ++i) x(i) = vel(rng) * (sign(rng) < 0 ? -1 : 1);  // away from |v| = 0
  return x;
}

TEST(Jacobian, StateJacobianMatchesFiniteDifferences) {
  std::mt19937_64 rng(21);
  for (Kinematics k : {Kinematics::kFull, Kinematics::kSimplified}) {
    const VehicleParams p = vehicle(k);
    Vec6 tau;
    tau << 1, -2, 0.5, 0.1, -0.05, 0.2;
    for (int trial = 0; trial < 50; ++trial) {
      const State x = randomState(rng);
      const Mat12 j = stateJacobian(p, x);
      for (int c = 0; c < 12; ++c) {
        const double h = 1e-6;
        State xp = x, xm = x;
        xp(c) += h;
        xm(c) -= h;
        const State fd = (derivative<double>(p, xp, tau) - derivative<double>(p, xm, tau)) / (2 * h);
        EXPECT_LT((j.col(c) - fd).cwiseAbs().maxCoeff(), 1e-6 * (1 + fd.cwiseAbs().maxCoeff()))
            << "column " << c << " trial " << trial;
      }
    }
  }
}

TEST(Jacobian, Rk4StepSensitivitiesMatchFiniteDifferences) {
  std::mt19937_64 rng(4);
  const VehicleParams p = vehicle(Kinematics::kFull);
  const double l = 0.211;
  const AllocMatrix s = allocationFromGeometry({{"a", {0, l, 0}, {1, 0, 0}},
                                                {"b", {0, -l, 0}, {1, 0, 0}},
                                                {"c", {0, 0, l}, {0, 1, 0}},
                                                {"d", {0, 0, -l}, {0, 1, 0}},
                                                {"e", {l, 0, 0}, {0, 0, 1}},
                                                {"f", {-l, 0, 0}, {0, 0, 1}}});
  ThrustVec u(6);
  u << 3, -2, 1, 0.5, -4, 6;
  const Vec6 tau_e = (Vec6() << 0.5, 0.2, -0.1, 0, 0, 0.01).finished();
  for (int trial = 0; trial < 20; ++trial) {
    const State x = randomState(rng);
    Mat12 phi;
    Mat12xN gamma;
    rk4StepWithJacobians(p, s, x, u, tau_e, 0.02, &phi, &gamma);
    const double h = 1e-6;
    for (int c = 0; c < 12; ++c) {
      State xp = x, xm = x;
      xp(c) += h;
      xm(c) -= h;
      const State fd = (rk4StepWithJacobians(p, s, xp, u, tau_e, 0.02, nullptr, nullptr) -
                        rk4StepWithJacobians(p, s, xm, u, tau_e, 0.02, nullptr, nullptr)) /
                       (2 * h);
      EXPECT_LT((phi.col(c) - fd).cwiseAbs().maxCoeff(), 1e-7) << "x column " << c;
    }
    for (int c = 0; c < 6; ++c) {
      ThrustVec up = u, um = u;
      up(c) += h;
      um(c) -= h;
      const State fd = (rk4StepWithJacobians(p, s, x, up, tau_e, 0.02, nullptr, nullptr) -
                        rk4StepWithJacobians(p, s, x, um, tau_e, 0.02, nullptr, nullptr)) /
                       (2 * h);
      EXPECT_LT((gamma.col(c) - fd).cwiseAbs().maxCoeff(), 1e-8) << "u column " << c;
    }
  }
}

}  // namespace
}  // namespace holdfast::model
