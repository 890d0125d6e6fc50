// The data the cost functions of the receding-horizon problem read, shared
// by mpc.cpp (the residual blocks, TinySolver, ceres::Problem) and
// mpc_riccati.cpp (the stage-structured Levenberg-Marquardt step). Internal
// to common/control: include mpc.h instead.
#pragma once

#include <algorithm>
#include <vector>

#include "common/control/mpc.h"
#include "common/control/small_qp.h"
#include "common/control/thruster_lag.h"
#include "common/model/jacobian.h"

namespace holdfast::control {

struct Mpc::Shared {
  const model::VehicleParams* model = nullptr;
  const MpcOptions* opt = nullptr;
  int n = 0;
  int horizon = 0;
  MpcInput in;
  Vec12 sqrt_q = Vec12::Zero(), sqrt_z = Vec12::Zero();
  bool cost_to_go = false;
  Eigen::Matrix<double, 12, 12> terminal = Eigen::Matrix<double, 12, 12>::Zero();
  // The same, with each axis scaled by sqrt(axis_share), per solve.
  Vec12 sqrt_q0 = Vec12::Zero(), sqrt_z0 = Vec12::Zero();
  Eigen::Matrix<double, 12, 12> terminal0 = Eigen::Matrix<double, 12, 12>::Zero();
  mutable model::Mat12 terminal_g = model::Mat12::Zero();  // d r_T / d x_N
  double sqrt_y = 0.0, sqrt_wb = 0.0, sqrt_wc = 0.0;
  // (18) as rows a_r^T (u0 - u_omega) <= tol_r: one row (as printed) or one
  // per axis (E17), each stored as its unit normal and the offset
  // a_unit^T u_omega + tol_r / |a_r|; an inactive row (a_r = 0, or a
  // tolerance that puts the hyperplane out of reach) is skipped.
  struct ContractionRow {
    bool active = false;
    model::ThrustVec a_unit;
    double a_dot_uomega = 0.0;
    double backoff = 0.0;  // <= options' back-off, so the penalty stays satisfiable
  };
  std::vector<ContractionRow> rows;
  bool contraction_active = false;  // any row
  // Rollout scratch, sized once.
  mutable std::vector<model::Mat12> phi;
  mutable std::vector<model::Mat12xN> gamma;
  // Thruster lag (MpcOptions::thruster_time_constant_s): the effective
  // thrust of stage k is lag_a(k) T_0 + sum_j lag_c(k, j) u_j.
  bool lag = false;
  ThrusterLag lag_over_stage;  // beta and alpha over one stage (set with `lag`)
  Eigen::MatrixXd lag_c;
  Eigen::VectorXd lag_a;
  // The thrust of stage k for the plan `params` (the plan itself without lag).
  template <typename T>
  void stageThrust(T const* const* params, int k, Eigen::Matrix<T, Eigen::Dynamic, 1, 0, model::kMaxThrusters, 1>* u) const {
    u->resize(n);
    for (int i = 0; i < n; ++i) {
      if (!lag) {
        (*u)(i) = params[k][i];
        continue;
      }
      T acc = T(lag_a(k) * (in.thrust_now.size() == n ? in.thrust_now(i) : 0.0));
      for (int j = 0; j <= k; ++j) acc += T(lag_c(k, j)) * params[j][i];
      (*u)(i) = acc;
    }
  }

  // Thruster i's box as the penalties act from it and the constrained step
  // keeps it: [lower + back, upper - back], back = min(backoff, width / 4).
  void backedOff(int i, double* lo, double* hi) const {
    const double back = std::min(opt->bound_backoff_n, 0.25 * (in.upper(i) - in.lower(i)));
    *lo = in.lower(i) + back;
    *hi = in.upper(i) - back;
  }
  // The reference for the state after stage k (x_{k+1}).
  const Vec6& refAfter(int k) const {
    if (in.eta_ref.empty()) return in.eta_d;
    const size_t j = std::min(static_cast<size_t>(k + 1), in.eta_ref.size() - 1);
    return in.eta_ref[j];
  }
  // x_1..x_N from x0 for the plan `params` (one pointer per stage): the
  // state residuals (12 (N + 1)), and with want_j phi, gamma (of the stage
  // thrust) and terminal_g. False when the rollout leaves the finite numbers.
  //
  // `record` keeps the RK4 stages of a rollout without want_j (a trial
  // plan); `from_record` with want_j linearises the plan recorded last
  // without integrating it again: the caller's promise that `params` is that
  // plan (solveRiccati, after accepting a trial; issue #14).
  enum class Pass { kPlain, kRecord, kFromRecord };
  bool rollout(double const* const* params, double* residuals, bool want_j, Pass pass = Pass::kPlain) const;
  mutable std::vector<model::Rk4Stages> stages;  // horizon x substeps, Pass::kRecord's
  mutable std::vector<State> ends;               // x_1..x_N of that rollout
  mutable bool recorded = false;                 // stages and ends hold a whole rollout
  State errorOf(const State& x, int k) const {
    State e = x;
    e.head<6>() = model::poseError(x.head<6>(), refAfter(k));
    return e;
  }
};

// The Riccati solver's scratch (mpc_riccati.cpp).
constexpr int kMaxZ = 12 + model::kMaxThrusters;
using MatZ = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxZ, kMaxZ>;
using MatZN = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxZ, model::kMaxThrusters>;
using MatNZ = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, model::kMaxThrusters, kMaxZ>;
using MatN = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, model::kMaxThrusters, model::kMaxThrusters>;
using VecZ = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxZ, 1>;
using VecN = model::ThrustVec;

struct Mpc::Riccati {
  int nh = 0, n = 0, nz = 0;
  int unit = 0;  // how many of the stage matrices' first columns are unit vectors (0 or 3)
  double alpha = 0.0, beta = 0.0;  // the lag (nz = 12 + n), else unused
  // Stage terms: which cost blocks act on which stage, and where their rows go.
  struct StageTerm {
    int cost = 0;
    int stage = 0;
    int row = 0;  // in the residual vector after the rollout's 12 (N + 1)
  };
  std::vector<StageTerm> terms;
  int rows = 0;  // all residuals
  std::vector<double> jac_scratch;
  // Linearisation at the current plan.
  std::vector<MatZ> a;
  std::vector<MatZ> at;  // a's first 12 rows transposed (nz x 12), filled for the fixed-size sweeps only: their products over a's rows vectorise
  std::vector<MatZN> b;
  std::vector<MatNZ> bt;  // b's first 12 rows transposed (n x 12), for the same reason
  std::vector<MatN> r0;  // J_k^s^T J_k^s
  std::vector<VecN> gs;  // J_k^s^T r_k^s
  Eigen::VectorXd r;     // residuals at the plan
  MatZ w_end;            // the state cost of z_N and its linear term at the plan (Sweeps::terminal):
  VecZ mu_end;           // the start of every backward sweep until the next linearisation
  // The last stage's damping-free terms at the plan, from the Gramian (whose
  // W_N is the sweeps' P_N): H less the damping, B^T P A, g, A^T P A, A^T pv.
  // Only h_last's lower triangle and diagonal are set (step() reads no more).
  MatN h_last;
  MatNZ f_last;
  VecN g_last;
  MatZ ata_last;
  VecZ atpv_last;
  // Riccati gains and the step.
  std::vector<MatNZ> gain;
  std::vector<VecN> feed;
  // Per parameter: diag(J^T J), J^T r, the Jacobi scaling, the damping.
  Eigen::VectorXd diag, grad, scaling, damping, dx, x, x_new;
  Eigen::VectorXd r_new;
  std::vector<const double*> ptrs;
  // The constrained step (solver "riccati_qp"): each stage's Hessian, cross
  // term and gradient of the step problem (damped), the step's bounds per
  // parameter (the backed-off box less the plan) and the active set of the
  // stages after the first (0 free, -1 at its lower bound, +1 at its upper,
  // 2 pinned: a failed thruster). The first move's QP (box and (18)).
  std::vector<MatN> hs;
  std::vector<MatNZ> fs;
  std::vector<VecN> gks;
  std::vector<MatZ> ps;  // per stage k, the cost-to-go of z_{k+1} that the last pass used
  std::vector<VecZ> pvs;
  Eigen::VectorXd lo, hi, dlo, dhi, qgrad;
  std::vector<signed char> act;
  SmallQp qp0;
  bool optimal = false;          // the last step's active set settled

};

}  // namespace holdfast::control
