#include "common/control/small_qp.h"

#include <algorithm>
#include <cmath>

#include "common/util/vector_clones.h"

namespace holdfast::control {

namespace {

// At a compile-time size where it is known (six thrusters), else dynamic:
// Eigen's dynamic-size LLT and triangular solves go through its blocked
// kernels, which at 6 x 6 cost more than the arithmetic (issue #14:
// callgrind put 17.5 % of the constrained step's N = 5 solve here, 7.4 %
// in the triangular solver alone).
template <int N>
SmallQpResult solveAt(const SmallQp& qp, SmallQp::Vec* xp, int max_iterations, double tol) {
  constexpr int MN = N == Eigen::Dynamic ? kQpMaxVars : N;
  using Mat = Eigen::Matrix<double, N, N, 0, MN, MN>;
  using Vec = Eigen::Matrix<double, N, 1, 0, MN, 1>;
  using MatWN = Eigen::Matrix<double, Eigen::Dynamic, N, 0, MN, MN>;  // A_W: nw x n
  using MatNW = Eigen::Matrix<double, N, Eigen::Dynamic, 0, MN, MN>;  // H^-1 A_W^T: n x nw
  using MatW = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, MN, MN>;
  using VecW = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, MN, 1>;
  SmallQpResult out;
  Vec x = *xp;
  const auto done = [&] {
    *xp = x;
    return out;
  };
  const int n = static_cast<int>(qp.g.size());
  const int m = 2 * n + qp.rows;  // x_i <= hi_i, -x_i <= -lo_i, then the rows
  // Constraint j as a^T x <= b: its product with v and its right-hand side.
  const auto dot = [&](int j, const Vec& v) {
    if (j < n) return v(j);
    if (j < 2 * n) return -v(j - n);
    return qp.c[j - 2 * n].dot(v);
  };
  const auto rhs = [&](int j) {
    if (j < n) return qp.hi(j);
    if (j < 2 * n) return -qp.lo(j - n);
    return qp.e[j - 2 * n];
  };
  const auto row = [&](int j, Vec* a) {
    if (j < 2 * n) {
      a->setZero(n);
      (*a)(j % n) = j < n ? 1.0 : -1.0;
    } else {
      *a = qp.c[j - 2 * n];
    }
  };
  for (int j = 0; j < m; ++j) {
    if (dot(j, x) - rhs(j) > tol) return done();
  }
  const Mat h = qp.h;
  const Vec g = qp.g;
  const Eigen::LLT<Mat> llt(h);
  if (llt.info() != Eigen::Success) return done();
  out.ok = true;
  // The working set: indices of constraints held as equalities. Started empty;
  // a blocking constraint is never a combination of the working ones (the
  // step lies in their null space and not in its), so they stay independent.
  int work[kQpMaxVars];
  int nw = 0;
  const auto inWork = [&](int j) { return std::find(work, work + nw, j) != work + nw; };
  MatWN aw;   // A_W (nw x n)
  MatNW haw;  // H^-1 A_W^T (n x nw)
  Vec a, p, gk;
  VecW lambda;
  for (out.iterations = 0; out.iterations < max_iterations; ++out.iterations) {
    gk = h * x + g;
    // The equality-constrained step: H p + gk + A_W^T lambda = 0, A_W p = 0.
    lambda.setZero(nw);
    const Vec hg = llt.solve(gk);  // H^-1 gk
    if (nw > 0) {
      aw.setZero(nw, n);
      for (int w = 0; w < nw; ++w) {
        row(work[w], &a);
        aw.row(w) = a.transpose();
      }
      haw = llt.solve(MatNW(aw.transpose()));
      const MatW s = aw * haw;
      lambda = s.ldlt().solve(VecW(-(aw * hg)));
      p = -(hg + haw * lambda);
    } else {
      p = -hg;
    }
    if (!p.allFinite() || !lambda.allFinite()) {
      out.ok = false;
      return done();
    }
    if (p.template lpNorm<Eigen::Infinity>() <= 1e-12 * (1.0 + x.template lpNorm<Eigen::Infinity>())) {
      int drop = -1;
      double most = -tol;
      for (int w = 0; w < nw; ++w) {
        if (lambda(w) < most) {
          most = lambda(w);
          drop = w;
        }
      }
      if (drop < 0) {
        out.optimal = true;
        return done();
      }
      work[drop] = work[--nw];
      continue;
    }
    // The longest step along p up to 1 that keeps every other constraint.
    double alpha = 1.0;
    int block = -1;
    for (int j = 0; j < m; ++j) {
      if (inWork(j)) continue;
      const double ap = dot(j, p);
      if (ap <= 1e-14) continue;
      const double t = std::max(0.0, (rhs(j) - dot(j, x)) / ap);
      if (t < alpha) {
        alpha = t;
        block = j;
      }
    }
    x += alpha * p;
    if (block >= 0 && nw < n) work[nw++] = block;
  }
  return done();
}

}  // namespace

HOLDFAST_VECTOR_CLONES SmallQpResult solveSmallQp(const SmallQp& qp, SmallQp::Vec* x, int max_iterations, double tol) {
  if (qp.g.size() == 6) return solveAt<6>(qp, x, max_iterations, tol);
  return solveAt<Eigen::Dynamic>(qp, x, max_iterations, tol);
}

}  // namespace holdfast::control
