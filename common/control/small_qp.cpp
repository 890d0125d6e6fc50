#include "common/control/small_qp.h"

#include <algorithm>
#include <cmath>

namespace holdfast::control {

SmallQpResult solveSmallQp(const SmallQp& qp, SmallQp::Vec* xp, int max_iterations, double tol) {
  using Mat = SmallQp::Mat;
  using Vec = SmallQp::Vec;
  SmallQpResult out;
  Vec& x = *xp;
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
    if (dot(j, x) - rhs(j) > tol) return out;
  }
  const Eigen::LLT<Mat> llt(qp.h);
  if (llt.info() != Eigen::Success) return out;
  out.ok = true;
  // The working set: indices of constraints held as equalities. Started empty;
  // a blocking constraint is never a combination of the working ones (the
  // step lies in their null space and not in its), so they stay independent.
  int work[kQpMaxVars];
  int nw = 0;
  const auto inWork = [&](int j) { return std::find(work, work + nw, j) != work + nw; };
  Mat aw, haw;  // A_W (nw x n) and H^-1 A_W^T (n x nw)
  Vec a, p, gk, lambda;
  for (out.iterations = 0; out.iterations < max_iterations; ++out.iterations) {
    gk = qp.h * x + qp.g;
    // The equality-constrained step: H p + gk + A_W^T lambda = 0, A_W p = 0.
    lambda.setZero(nw);
    const Vec hg = llt.solve(gk);  // H^-1 gk
    if (nw > 0) {
      aw.setZero(nw, n);
      for (int w = 0; w < nw; ++w) {
        row(work[w], &a);
        aw.row(w) = a.transpose();
      }
      haw = llt.solve(Mat(aw.transpose()));
      const Mat s = aw * haw;
      lambda = s.ldlt().solve(Vec(-(aw * hg)));
      p = -(hg + haw * lambda);
    } else {
      p = -hg;
    }
    if (!p.allFinite() || !lambda.allFinite()) {
      out.ok = false;
      return out;
    }
    if (p.lpNorm<Eigen::Infinity>() <= 1e-12 * (1.0 + x.lpNorm<Eigen::Infinity>())) {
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
        return out;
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
  return out;
}

}  // namespace holdfast::control
