#include "common/model/allocation.h"

#include <gtest/gtest.h>

#include "tests/support/sasuv6_model.h"

#include <random>

namespace holdfast::model {
namespace {

AllocMatrix printed() {
  AllocMatrix s(6, 6);
  s << 0.07974, 0.08643, 0.08127, 0.08270, 0, 0,  //
      0.06032, 0.05029, -0.05824, -0.05610, 0, 0,   //
      0.02945, -0.03302, -0.02847, 0.03505, 0, 0,   //
      0, 0, 0, 0, 0.02945, -0.03302,                //
      0, 0, 0, 0, -0.03302, -0.02847,               //
      0, 0, 0, 0, -0.02847, 0.03505;
  return s;
}

TEST(Allocation, GeometryColumnsAreForceAndMoment) {  // paper E4
  const AllocMatrix s = testing::sasuv6Allocation();
  // Body frame x forward, y starboard, z down. The starboard x thruster
  // pushing forward turns the bow to port: r x d = (0, l, 0) x (1, 0, 0) = (0, 0, -l).
  EXPECT_NEAR(s(0, 0), 1.0, 1e-15);
  EXPECT_NEAR(s(5, 0), -0.211, 1e-15);
  EXPECT_NEAR(s(3, 2), -0.211, 1e-15);  // pushing starboard below the centre lifts starboard
  EXPECT_NEAR(s(4, 4), -0.211, 1e-15);  // pushing down at the bow pitches the nose down
}

TEST(Allocation, PseudoInverseRoundTripsOnSasuv6) {
  const AllocMatrix s = testing::sasuv6Allocation();
  const AllocationAnalysis a = analyseAllocation(s, 1e-9);
  EXPECT_EQ(a.rank, 6);
  EXPECT_EQ(a.rank_sst, 6);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> d(-5.0, 5.0);
  for (int k = 0; k < 100; ++k) {
    Vec6 tau;
    for (int i = 0; i < 6; ++i) tau(i) = d(rng);
    EXPECT_LT((s * (a.pinv * tau) - tau).norm(), 1e-12 * (1 + tau.norm()));
  }
  EXPECT_TRUE(std::isfinite(a.condition_number));
}

TEST(Allocation, PrintedMatrixHasRankFiveAndAFiniteInverse) {  // paper E4
  const AllocationAnalysis a = analyseAllocation(printed(), 1e-9);
  EXPECT_EQ(a.rank, 5);
  EXPECT_EQ(a.rank_sst, 5);
  ASSERT_EQ(a.singular_values.size(), 6u);
  const double expect[6] = {0.165, 0.113, 0.063, 0.063, 0.044, 0.0};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(a.singular_values[static_cast<size_t>(i)], expect[i], 1e-3);
  EXPECT_TRUE(std::isinf(a.condition_number));
  EXPECT_TRUE(a.pinv.allFinite());
  EXPECT_NEAR(a.j_plus, 32.07, 0.01);
  // The pseudo-inverse is still the Moore-Penrose one: S S+ S = S.
  const AllocMatrix s = printed();
  EXPECT_LT((s * a.pinv * s - s).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Allocation, PrintedMatrixPerAxisAuthorityIsBelowThePapersCurrents) {  // paper E4
  const Vec6 f = maxAxisForce(printed(), 8.0);
  EXPECT_NEAR(f(0), 2.64, 0.01);
  EXPECT_NEAR(f(1), 1.80, 0.01);
  EXPECT_NEAR(f(2), 1.01, 0.01);
  EXPECT_LT(f(2), 2.0);  // less than the moderate experiment's 2 N current
}

TEST(Allocation, PrintedMatrixIsNotMadeOfThrusters) {  // docs/paper-errata.md E15
  const AllocMatrix s = printed();
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(s.col(i).head<3>().norm(), 0.105, 0.002) << i;  // not 1
  for (int i = 4; i < 6; ++i) {
    EXPECT_EQ(s.col(i).head<3>().norm(), 0.0) << i;  // a pure couple
    EXPECT_GT(s.col(i).tail<3>().norm(), 0.05) << i;
  }
  // Every geometric column has a unit force part.
  const AllocMatrix g = testing::sasuv6Allocation();
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(g.col(i).head<3>().norm(), 1.0, 1e-15);
}

TEST(Allocation, FailedThrusterColumnIsRemoved) {
  std::vector<bool> healthy(6, true);
  healthy[4] = false;
  const AllocMatrix s = withHealth(testing::sasuv6Allocation(), healthy);
  EXPECT_EQ(s.col(4).norm(), 0.0);
  // One of a pair lost: heave and pitch are now tied together, rank 5.
  EXPECT_EQ(analyseAllocation(s, 1e-9).rank, 5);
}

TEST(Allocation, MaxNormOverBoxFindsTheCorner) {
  const AllocMatrix s = testing::sasuv6Allocation();
  // All six thrusters contribute to three orthogonal axes: |(16, 16, 16)|.
  EXPECT_NEAR(maxNormOverBox(s.topRows<3>(), 8.0), 16.0 * std::sqrt(3.0), 1e-12);
}

}  // namespace
}  // namespace holdfast::model

namespace holdfast::model {
namespace {

ThrustVec box(int n, double v) { return ThrustVec::Constant(n, v); }

TEST(BoundedAllocation, InsideTheBoxItIsThePseudoInverse) {
  const AllocMatrix s = testing::sasuv6Allocation();
  const AllocationAnalysis a = analyseAllocation(s, 1e-9);
  Vec6 tau;
  tau << 3, -2, 1, 0.2, -0.3, 0.1;
  const BoundedAllocation b = allocateBounded(s, tau, box(6, -8), box(6, 8));
  EXPECT_LT((b.u - a.pinv * tau).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT(b.unallocated.norm(), 1e-6);
  EXPECT_FALSE(b.saturated);
}

TEST(BoundedAllocation, NeverExceedsTheLimitsAndIsOptimalOnTheBox) {
  const AllocMatrix s = testing::sasuv6Allocation();
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> d(-40, 40), t(-1, 1);
  for (int k = 0; k < 500; ++k) {
    Vec6 tau;
    for (int i = 0; i < 6; ++i) tau(i) = i < 3 ? d(rng) : 5 * t(rng);
    const BoundedAllocation b = allocateBounded(s, tau, box(6, -8), box(6, 8));
    ASSERT_LE(b.u.cwiseAbs().maxCoeff(), 8.0);
    // KKT: no feasible coordinate move lowers the residual.
    const double r0 = (s * b.u - tau).squaredNorm();
    for (int i = 0; i < 6; ++i) {
      for (double step : {-1e-4, 1e-4}) {
        ThrustVec v = b.u;
        v(i) = std::clamp(v(i) + step, -8.0, 8.0);
        EXPECT_GE((s * v - tau).squaredNorm(), r0 - 1e-9) << k << " " << i;
      }
    }
  }
}

TEST(BoundedAllocation, FailedThrusterStaysAtZeroAndTheOthersCarryOn) {
  const AllocMatrix s = testing::sasuv6Allocation();
  ThrustVec lo = box(6, -8), hi = box(6, 8);
  lo(0) = hi(0) = 0.0;  // x_starboard failed
  Vec6 tau = Vec6::Zero();
  tau(0) = 6.0;  // surge
  const BoundedAllocation b = allocateBounded(s, tau, lo, hi);
  EXPECT_EQ(b.u(0), 0.0);
  // The other x thruster gives the surge with a yaw moment it cannot cancel;
  // least squares balances the two: u = 6 / (1 + l^2).
  EXPECT_NEAR(b.u(1), 6.0 / (1 + 0.211 * 0.211), 1e-6);
  EXPECT_NEAR(b.unallocated(0), 6.0 - b.u(1), 1e-9);
}

TEST(BoundedAllocation, RankDeficientPaperMatrixStaysFinite) {
  const BoundedAllocation b = allocateBounded(printed(), (Vec6() << 5, 5, 5, 1, 1, 1).finished(), box(6, -8), box(6, 8));
  EXPECT_TRUE(b.u.allFinite());
  EXPECT_LE(b.u.cwiseAbs().maxCoeff(), 8.0);
}

}  // namespace
}  // namespace holdfast::model
