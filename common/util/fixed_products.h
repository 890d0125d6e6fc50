#pragma once
// Fixed-size matrix products as loops the compiler vectorises, with the
// same bits as Eigen's (issue #14).
//
// Eigen's vectorisation is off (vector_clones.h), so a fixed-size lazy
// product computes one coefficient after another, each a chain of scalar
// operations. The Riccati sweeps and the RK4 Jacobians, where perf put
// about 60 % of a replay's samples, are mostly such products. combine()
// does the same operations for every coefficient of a column in one loop
// over the rows, which the compiler vectorises, one lane per row: each lane
// computes what Eigen's scalar code computes, summed in Eigen's grouping
// (eigenSum). The check:
// FixedProducts.CombineGivesEigensFixedSizeProductsBits.
//
// No state, no allocation: header only, for common/model and common/control.

namespace holdfast::util {

// The sum of term(k) for k in [Start, Start + Length), grouped as Eigen
// groups a fixed-size sum: its unrolled reduction (Eigen/src/Core/Redux.h,
// redux_novec_unroller) halves the range, recursively. A fixed-size dot
// product, and each coefficient of a fixed-size lazy product, is that sum
// (as long as Eigen unrolls it: its cost within EIGEN_UNROLLING_LIMIT, true
// up to 18 terms and more). Summed in order it would not give the same bits.
template <int Start, int Length, typename T>
inline double eigenSum(const T& term) {
  if constexpr (Length == 1) {
    return term(Start);
  } else {
    return eigenSum<Start, Length / 2>(term) + eigenSum<Start + Length / 2, Length - Length / 2>(term);
  }
}

// out[i] = sum over k < K of m[k LD + i] v[k], for i in [from, to): for a
// column-major m with leading dimension LD, the coefficients from..to-1 of
// m.leftCols<K>().lazyProduct(v), each summed as Eigen sums it, so the same
// bits, in one loop over i.
template <int K, int LD>
inline void combine(const double* __restrict m, const double* __restrict v, int from, int to,
                    double* __restrict out) {
  for (int i = from; i < to; ++i) out[i] = eigenSum<0, K>([&](int k) { return m[k * LD + i] * v[k]; });
}

}  // namespace holdfast::util
