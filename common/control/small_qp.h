// A small dense convex QP by the primal active-set method (Nocedal & Wright,
// Numerical Optimization, 2nd ed., algorithm 16.3):
//   min 1/2 x^T H x + g^T x   s.t.  lo <= x <= hi,  c_r^T x <= e_r,
// with H symmetric positive definite, from a feasible start. Used for the
// first move of the constrained Riccati step (mpc_riccati.cpp): the thrust
// box and the rows of (18) on u_0, at most 16 variables and 6 rows.
// No allocation: fixed-capacity types.
#pragma once

#include <Eigen/Dense>

#include "common/model/types.h"

namespace holdfast::control {

constexpr int kQpMaxVars = model::kMaxThrusters;
constexpr int kQpMaxRows = 6;

struct SmallQp {
  using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kQpMaxVars, kQpMaxVars>;
  using Vec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kQpMaxVars, 1>;
  Mat h;
  Vec g, lo, hi;
  // The general rows c_r^T x <= e_r (at most kQpMaxRows).
  int rows = 0;
  Vec c[kQpMaxRows];
  double e[kQpMaxRows] = {};
};

struct SmallQpResult {
  bool ok = false;     // false: H not positive definite, or the start infeasible by more than the tolerance
  bool optimal = false;  // the KKT conditions hold (else the iteration cap ended it; x is feasible)
  int iterations = 0;
};

// Solves from *x (which must be feasible to within `tol`); *x stays feasible.
SmallQpResult solveSmallQp(const SmallQp& qp, SmallQp::Vec* x, int max_iterations = 60, double tol = 1e-9);

}  // namespace holdfast::control
