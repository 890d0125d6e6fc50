// The receding-horizon least-squares problem (14)-(18) on Ceres, shared by
// MPC, LMPC and LBMPC. Decision variables: N x n piecewise-constant thrusts
// (the paper's u). Residuals:
//   * sqrt(mu X) (lambda_k - lambda_d) at every node k = 1..N and
//     sqrt(Z) (lambda_N - lambda_d), the model (15) rolled out with RK4 from
//     the measured state (16);
//   * sqrt(mu Y) u_k per stage;
//   * the thrust box (17) as a penalty with a small back-off (or Ceres'
//     parameter bounds);
//   * for LMPC and LBMPC the contraction constraint (18), which is linear in
//     the first move (paper E12): a^T (u_0 - u_omega) <= 0 with a = S^T nu,
//     as a penalty on the signed distance to that hyperplane, with a back-off.
// The problem is built once; every solve only updates its data and warm start.
// No clocks, no I/O: the solve time is Ceres' own figure.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include "common/model/dynamics.h"

namespace ceres {
class CostFunction;
}

namespace holdfast::control {

using model::State;
using model::ThrustVec;
using model::Vec6;
using Vec12 = Eigen::Matrix<double, 12, 1>;

// kPenalty: (17) as penalty residuals (the design's); kCeresBounds: Ceres'
// parameter bounds; kSaturation: u = c + h tanh(z) over the box, which no
// solver step can leave.
enum class BoundHandling { kPenalty, kCeresBounds, kSaturation };
enum class Derivatives { kAnalytic, kAutodiff };
// kTiny: ceres::TinySolver on the same residuals (dense LM, no per-solve
// preprocessing); kProblem: a ceres::Problem (needed for parameter bounds);
// kRiccati: TinySolver's Levenberg-Marquardt iteration, step for step, with
// its dense normal equations replaced by a Riccati recursion over the stages
// (mpc_riccati.cpp): the same iterates, at a cost linear in the horizon.
// Penalty bounds and analytic derivatives only.
// kRiccatiQp: the same iteration, but each step keeps the box (17) and the
// rows of (18) as linear constraints (an active set over the Riccati sweeps,
// a small dense QP for the first move), so that every iterate is feasible
// and the penalties never see a trial step outside them.
enum class SolverBackend { kTiny, kProblem, kRiccati, kRiccatiQp };
// (18) as printed: one scalar inequality on the total Lyapunov power; or one
// per axis, nu_i (S (u0 - u_omega))_i <= tol / 6, which implies it and keeps
// the optimiser from trading power between axes (paper E17).
enum class ContractionForm { kScalar, kPerAxis };

struct MpcOptions {
  int horizon = 5;                 // N
  double sample_period_s = 0.02;   // mu
  int substeps = 1;                // RK4 steps per sample in the rollout
  Vec12 state_weight = Vec12::Ones();     // X diagonal
  Vec12 terminal_weight = Vec12::Ones();  // Z diagonal (terminal_cost_to_go false)
  // Terminal cost: the diagonal Z on (e, nu) of (14), or the cost-to-go of the
  // secondary law: r = T (e, eta_dot) with T^T T the Lyapunov-equation cost
  // of the linearised closed loop per axis (see terminalCostToGo()).
  bool terminal_cost_to_go = false;
  Eigen::Matrix<double, 12, 12> terminal_factor = Eigen::Matrix<double, 12, 12>::Zero();
  double input_weight = 1e-2;             // Y = y I
  bool contraction = true;                // LMPC / LBMPC; false: plain MPC
  BoundHandling bounds = BoundHandling::kPenalty;
  double bound_penalty_weight = 1e4;
  double bound_backoff_n = 0.01;          // the penalty acts from u_max - backoff
  double contraction_penalty_weight = 1e4;
  double contraction_backoff_n = 0.01;    // distance kept from the (18) hyperplane, N
  double contraction_smoothing_n = 0.0;   // softplus width of the (18) penalty; 0: plain hinge
  // (18) relaxed: nu^T S (u0 - u_omega) <= tolerance (W); 0: as printed (E17).
  double contraction_tolerance_w = 0.0;
  ContractionForm contraction_form = ContractionForm::kScalar;
  Derivatives derivatives = Derivatives::kAnalytic;
  int max_iterations = 20;
  double max_solver_time_s = 0.0;         // <= 0: no wall-clock limit (lockstep determinism)
  double function_tolerance = 1e-10;
  SolverBackend backend = SolverBackend::kTiny;
  bool normal_cholesky = false;           // DENSE_NORMAL_CHOLESKY instead of DENSE_QR
  double initial_trust_region_radius = 1e4;
  // kRiccatiQp: active-set passes per step (each one backward and one
  // forward sweep). 1 is faster (replay p99 N = 20 1.62 against about
  // 2.2 ms) but further from IPOPT's optimum: tools/holdfast bench at
  // 85a677c, IPOPT peer, cost within 1 % on 99.6 % of the N = 5 solves and
  // 78.9 % at N = 20, against 100 % and 93.2 % with 2 (docs/controllers.md).
  int qp_passes = 2;
  // kRiccatiQp: each step's first active set also holds the moves the last
  // step's set ended holding at a bound that they are still at (the same
  // solve's previous step; the first step starts from the gradient's alone).
  // Measured (callgrind, BM_LbmpcSolveQpWarm, issue #14): mean iterations
  // 7.64 -> 6.95 at N = 5 and 18.35 -> 16.49 at N = 20, mean cost lower at
  // both. false: the gradient's set at every step (tests compare the two).
  bool qp_warm_working_set = true;
  // The thrusters' first-order response in the prediction (issue #11): the
  // thrust over stage k is the mean of the lagged response to the commands,
  // v_k = a_k T_0 + sum_j c_kj u_j (linear in the plan). 0: thrust at once.
  double thruster_time_constant_s = 0.0;
  // solve() moves its solution into the backed-off box and its first move
  // onto the right side of (18), as it does the warm start (issue #14).
  // false: the solution as the solver left it (tests of the controller's
  // exact check, which then refuses a first move outside either).
  bool restore_feasibility = true;
};

// What one solve needs: the measured state and everything held over the horizon.
struct MpcInput {
  State x0 = State::Zero();
  Vec6 eta_d = Vec6::Zero();
  // Issue #12, guidance: the reference over the horizon, stage j = j periods
  // ahead (0: now); stage k's state error uses eta_ref[k + 1]. Empty: eta_d
  // held; shorter than N + 1: its last entry held.
  std::vector<Vec6> eta_ref;
  Vec6 tau_e_body = Vec6::Zero();   // disturbance estimate, held in the body frame
  ThrustVec u_omega;                // thrust of the secondary law (18)
  ThrustVec lower, upper;           // per-thruster bounds (a failed thruster: 0, 0)
  model::AllocMatrix s;             // allocation matrix with failed columns zeroed
  // Per axis, how much of it the thrusters can still act on (1: all): the
  // state residuals of an axis are scaled by its square root, so a lost
  // degree of freedom stops competing with the ones that are left.
  Vec6 axis_share = Vec6::Ones();
  // With a thruster time constant: the thrust the thrusters give at x0 (the
  // controller's estimate from the commands it has sent). Empty: zero.
  ThrustVec thrust_now;
};

struct MpcSummary {
  int iterations = 0;
  int accepted_steps = 0;      // iterations that moved the plan (the rest were rejected)
  double initial_cost = 0.0;
  double cost = 0.0;
  const char* termination = "";  // Ceres' termination type (static string)
  double solve_time_s = 0.0;   // Ceres' total time (wall clock, for reports only)
  bool usable = false;         // Ceres returned a solution that can be checked
  bool time_limit_hit = false; // max_solver_time_s ended the solve (not deterministic)
  bool aborted = false;        // the abort flag ended it
  // How far the solution was moved into the backed-off box and onto the
  // right side of (18) (solve()): the largest change of a move, N.
  double feasibility_shift_n = 0.0;
};

// The factor T (12 x 12, acting on (e, eta_dot)) of the secondary law's
// cost-to-go: per axis, P solves A^T P + P A = -Q for the linearised closed
// loop m e'' = -kp e - (kd + d) e' with Q = diag(X_e, X_v), and T_i = chol(P).
// Axes with kp <= 0 get a zero block. `inertia` and `linear_drag` are the
// model's, `state_weight` is X.
Eigen::Matrix<double, 12, 12> terminalCostToGo(const Vec6& inertia, const Vec6& linear_drag, const Vec6& kp,
                                               const Vec6& kd, const Vec12& state_weight);

class ProblemBackend;  // problem_backend.h

class Mpc {
 public:
  Mpc(model::VehicleParams model, int thrusters, MpcOptions options);
  ~Mpc();
  Mpc(const Mpc&) = delete;
  Mpc& operator=(const Mpc&) = delete;

  // Solves from the current warm start. `abort` (may be null) is polled
  // between iterations; setting it ends the solve early.
  MpcSummary solve(const MpcInput& input, const std::atomic<bool>* abort);

  // The plan (N x n, stage-major) after a solve.
  const std::vector<double>& plan() const { return plan_; }
  ThrustVec firstMove() const;

  // Warm starts: the shifted previous plan after a step that applied it, or a
  // constant plan (the applied thrust after a fallback step).
  void shiftWarmStart();
  void setWarmStart(const ThrustVec& u);
  void setPlan(const std::vector<double>& plan) { plan_ = plan; }

  const MpcOptions& options() const { return options_; }
  int thrusters() const { return n_; }

  // (18) on the first move as the half-spaces normal^T u_0 <= offset that
  // this input makes active (N; the normals are unit vectors), without the
  // penalty's back-off: what an exact constraint check or a peer solver with
  // hard constraints uses.
  struct HalfSpace {
    ThrustVec normal;
    double offset = 0.0;
  };
  std::vector<HalfSpace> contractionHalfSpaces(const MpcInput& input);

  // All residuals and their Jacobian (rows x N n, column-major) at the
  // current plan for this input: for tests and diagnostics.
  bool evaluate(const MpcInput& input, Eigen::VectorXd* residuals, Eigen::MatrixXd* jacobian);

  struct Shared;   // the data the cost functions read (mpc_shared.h)
  struct Riccati;  // the Riccati solver's scratch (mpc_shared.h)

 private:
  void prepare(const MpcInput& input);  // the per-solve data of the cost functions
  // Moves the plan into the backed-off box and its first move onto the
  // right side of (18); returns the largest change of a move, N.
  double makePlanFeasible();
  MpcSummary solveTiny(const std::atomic<bool>* abort);
  MpcSummary solveProblem(const std::atomic<bool>* abort);
  MpcSummary solveRiccati(const std::atomic<bool>* abort);
  model::VehicleParams model_;
  int n_;
  MpcOptions options_;
  std::vector<double> plan_;
  std::vector<double> plan_before_;  // makePlanFeasible's copy
  std::unique_ptr<Shared> shared_;
  std::vector<std::unique_ptr<ceres::CostFunction>> costs_;
  std::vector<std::vector<int>> cost_blocks_;  // stage indices each cost reads
  std::unique_ptr<ProblemBackend> problem_;  // kProblem: from the module (problem_backend.h)
  struct Tiny;
  std::unique_ptr<Tiny> tiny_;
  std::unique_ptr<Riccati> riccati_;
  void makeRiccati();
};

}  // namespace holdfast::control
