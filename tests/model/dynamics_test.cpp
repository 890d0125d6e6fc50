#include "common/model/dynamics.h"

#include <gtest/gtest.h>

#include "tests/support/sasuv6_model.h"

#include <cmath>
#include <numbers>
#include <random>

namespace holdfast::model {
namespace {

Vec6 randomVec6(std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Vec6 v;
  for (int i = 0; i < 6; ++i) v(i) = u(rng);
  return v;
}

TEST(Coriolis, MatrixIsSkewSymmetricAndDoesNoWork) {  // paper E3, P-2
  const VehicleParams p = testing::sasuv6Vehicle();
  std::mt19937_64 rng(7);
  for (int k = 0; k < 1000; ++k) {
    const Vec6 nu = randomVec6(rng, 3.0);
    const Mat6 c = coriolisMatrix(p, nu);
    EXPECT_LT((c + c.transpose()).cwiseAbs().maxCoeff(), 1e-15);
    const double work = nu.dot(coriolisForce<double>(p, nu));
    EXPECT_NEAR(work, 0.0, 1e-12 * (1.0 + nu.squaredNorm()));
    EXPECT_LT((c * nu - coriolisForce<double>(p, nu)).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Coriolis, PrintedMatrixIsNotSkewSymmetric) {
  // The paper's (10), transcribed, so the erratum stays demonstrated.
  const VehicleParams p = testing::sasuv6Vehicle();
  const double mu = p.inertia(0), mv = p.inertia(1), mw = p.inertia(2);
  const double u = 0.3, v = -0.2, w = 0.1;
  Mat6 c;
  c << 0, 0, 0, 0, -mw * w, mv * v,  //
      0, 0, 0, mw * w, 0, -mu * u,   //
      0, 0, 0, -mv * v, mu * u, 0,   //
      0, -mw * w, mv * v, 0, 0, -(mw * w * w - mv * v * v),
      mw * w, 0, -mu * u, 0, 0, (mu * u * u - mw * w * w),
      -mv * v, mu * u, 0, -(mw * w * w - mv * v * v), (mw * w * w - mu * u * u), 0;
  EXPECT_GT((c + c.transpose()).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(Damping, DissipatesForAnyNonZeroVelocity) {  // P-4, paper E1
  const VehicleParams p = testing::sasuv6Vehicle();
  std::mt19937_64 rng(11);
  for (int k = 0; k < 1000; ++k) {
    const Vec6 nu = randomVec6(rng, 2.0);
    EXPECT_GT(nu.dot(dampingForce<double>(p, nu)), 0.0);
    EXPECT_GT(nu.dot(dampingMatrix(p, nu) * nu), 0.0);
  }
  EXPECT_EQ(dampingForce<double>(p, Vec6::Zero()).norm(), 0.0);
}

TEST(Rotation, IsOrthonormalWithUnitDeterminant) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> a(-3.0, 3.0), t(-1.4, 1.4);
  for (int k = 0; k < 1000; ++k) {
    const Mat3 r = rotation(a(rng), t(rng), a(rng));
    EXPECT_LT((r.transpose() * r - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-14);
  }
}

TEST(Rotation, MatchesKnownRotations) {
  constexpr double kPi = std::numbers::pi;
  // Yaw +90 deg: body x (forward) points along inertial y (east).
  EXPECT_LT((rotation(0.0, 0.0, kPi / 2) * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-15);
  // Pitch +90 deg (nose up): body x points along inertial -z (up in NED).
  EXPECT_LT((rotation(0.0, kPi / 2, 0.0) * Vec3::UnitX() + Vec3::UnitZ()).norm(), 1e-15);
  // Roll +90 deg (starboard down): body y points along inertial z (down).
  EXPECT_LT((rotation(kPi / 2, 0.0, 0.0) * Vec3::UnitY() - Vec3::UnitZ()).norm(), 1e-15);
  // zyx order: R = Rz Ry Rx.
  const double f = 0.3, th = -0.4, ps = 1.1;
  const Mat3 rz = Eigen::AngleAxisd(ps, Vec3::UnitZ()).toRotationMatrix();
  const Mat3 ry = Eigen::AngleAxisd(th, Vec3::UnitY()).toRotationMatrix();
  const Mat3 rx = Eigen::AngleAxisd(f, Vec3::UnitX()).toRotationMatrix();
  EXPECT_LT((rotation(f, th, ps) - rz * ry * rx).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Kinematics, EulerRateMatrixInvertsTheAngularVelocityMap) {
  // For small rotations about a fixed axis the Euler rates match; in general
  // T(Theta) must map body rates to the derivative of the zyx angles. Check by
  // finite differences of R: R_dot = R S(omega).
  const double f = 0.2, th = 0.3, ps = -0.7;
  const Vec3 omega(0.1, -0.2, 0.3);
  const Vec3 rates = eulerRate(f, th) * omega;
  const double h = 1e-7;
  const Mat3 rdot = (rotation(f + h * rates(0), th + h * rates(1), ps + h * rates(2)) -
                     rotation(f - h * rates(0), th - h * rates(1), ps - h * rates(2))) /
                    (2 * h);
  EXPECT_LT((rdot - rotation(f, th, ps) * skew<double>(omega)).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(Kinematics, SimplifiedUsesIdentityForAngles) {  // (12)
  Vec6 eta;
  eta << 1, 2, 3, 0.2, 0.3, 0.4;
  Vec6 nu;
  nu << 0.1, 0.2, 0.3, 0.4, 0.5, 0.6;
  const Vec6 d = etaDot(Kinematics::kSimplified, eta, nu);
  EXPECT_LT((d.tail<3>() - nu.tail<3>()).norm(), 1e-15);
  EXPECT_LT((d.head<3>() - etaDot(Kinematics::kFull, eta, nu).head<3>()).norm(), 1e-15);
}

TEST(Restoring, NetBuoyancyPushesUpAndCgBelowRightsRoll) {  // paper E10
  const VehicleParams p = testing::sasuv6Vehicle();
  const Vec6 g0 = restoringForce<double>(p, Vec6::Zero());
  // g is on the left of (11): M V_dot = -g, so g_z > 0 accelerates up (-z).
  EXPECT_NEAR(g0(2), 50.406 - 48.902, 1e-12);
  EXPECT_NEAR(g0.head<2>().norm() + g0.tail<3>().norm(), 0.0, 1e-15);
  Vec6 rolled = Vec6::Zero();
  rolled(3) = 0.2;
  // A positive roll gives a positive g_K, i.e. a moment -g_K back towards zero.
  EXPECT_GT(restoringForce<double>(p, rolled)(3), 0.0);
  VehicleParams off = p;
  off.restoring_forces = false;
  EXPECT_EQ(restoringForce<double>(off, rolled).norm(), 0.0);
  EXPECT_NEAR(restoringBound(p).maxCoeff(), 1.504, 1e-9);
}

TEST(WrapAngle, MapsToHalfOpenInterval) {
  constexpr double kPi = std::numbers::pi;
  EXPECT_DOUBLE_EQ(wrapAngle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrapAngle(-kPi), kPi);
  EXPECT_NEAR(wrapAngle(3.0 - (-3.0)), 6.0 - 2 * kPi, 1e-15);
  EXPECT_NEAR(wrapAngle(7 * kPi / 2), -kPi / 2, 1e-12);
  Vec6 e = poseError((Vec6() << 0, 0, 0, 0, 0, 3.0).finished(), (Vec6() << 0, 0, 0, 0, 0, -3.0).finished());
  EXPECT_NEAR(e(5), 6.0 - 2 * kPi, 1e-15);  // the short way: -0.283 rad
}

}  // namespace
}  // namespace holdfast::model
