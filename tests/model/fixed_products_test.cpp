// util::combine must give the bits of the Eigen products it replaces in the
// Riccati sweeps and the RK4 Jacobians (issue #14): the solver's results,
// and with them every recorded log's replay, depend on them to the last bit.
#include "common/util/fixed_products.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

namespace holdfast::util {
namespace {

template <int Rows, int Cols>
Eigen::Matrix<double, Rows, Cols> randomMatrix(std::mt19937_64& rng) {
  // Magnitudes over several decades, so that the grouping of a sum shows.
  std::normal_distribution<double> n;
  std::uniform_int_distribution<int> e(-6, 6);
  Eigen::Matrix<double, Rows, Cols> m;
  for (int i = 0; i < m.size(); ++i) m.data()[i] = n(rng) * std::ldexp(1.0, 3 * e(rng));
  return m;
}

// Every coefficient of m.leftCols<K>().lazyProduct(v) against combine, for
// the sizes the solver uses; returns how many differ. `in_order` counts the
// same against a sum in order instead (which must differ somewhere, or the
// test could not tell a wrong grouping).
template <int K, int LD, int Rows>
int mismatches(std::mt19937_64& rng, int from, bool in_order) {
  const Eigen::Matrix<double, LD, K> m = randomMatrix<LD, K>(rng);
  const Eigen::Matrix<double, K, 1> v = randomMatrix<K, 1>(rng);
  const Eigen::Matrix<double, Rows, 1> eigen = m.template topRows<Rows>().lazyProduct(v);
  Eigen::Matrix<double, Rows, 1> ours = Eigen::Matrix<double, Rows, 1>::Constant(-1.0);
  combine<K, LD>(m.data(), v.data(), from, Rows, ours.data());
  int bad = 0;
  for (int i = from; i < Rows; ++i) {
    double sum = m(i, 0) * v(0);
    for (int k = 1; k < K; ++k) sum += m(i, k) * v(k);
    if ((in_order ? sum : ours(i)) != eigen(i)) ++bad;
  }
  for (int i = 0; i < from; ++i) EXPECT_EQ(ours(i), -1.0) << "row " << i << " is before `from`";
  return bad;
}

template <int K, int LD, int Rows>
void expectSameBits(const char* what) {
  std::mt19937_64 rng(K * 100 + LD);
  int bad = 0, in_order = 0;
  for (int trial = 0; trial < 500; ++trial) {
    bad += mismatches<K, LD, Rows>(rng, trial % 4, false);
    in_order += mismatches<K, LD, Rows>(rng, 0, true);
  }
  EXPECT_EQ(bad, 0) << what << ": coefficients that differ from Eigen's";
  EXPECT_GT(in_order, 0) << what << ": a sum in order gave Eigen's bits every time, so this test cannot see the grouping";
}

TEST(FixedProducts, CombineGivesEigensFixedSizeProductsBits) {
  expectSameBits<12, 18, 18>("P A's column with the thrusters' lag (18 x 12 by 12)");
  expectSameBits<12, 12, 12>("P A's column without it (12 x 12 by 12)");
  expectSameBits<18, 18, 12>("a dz (12 x 18 by 18)");
  expectSameBits<6, 18, 18>("f^T gain's column (18 x 6 by 6)");
  expectSameBits<9, 12, 12>("RK4's g M (12 x 9 by 9)");
  expectSameBits<6, 12, 12>("RK4's g2 gv (12 x 6 by 6)");
}

TEST(FixedProducts, EigenSumIsTheGroupingOfEigensDotProduct) {
  std::mt19937_64 rng(7);
  int bad = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Matrix<double, 12, 1> a = randomMatrix<12, 1>(rng), b = randomMatrix<12, 1>(rng);
    if (a.dot(b) != eigenSum<0, 12>([&](int k) { return a(k) * b(k); })) ++bad;
    const Eigen::Matrix<double, 6, 1> c = randomMatrix<6, 1>(rng), d = randomMatrix<6, 1>(rng);
    if (c.dot(d) != eigenSum<0, 6>([&](int k) { return c(k) * d(k); })) ++bad;
  }
  EXPECT_EQ(bad, 0);
}

}  // namespace
}  // namespace holdfast::util
