#include "common/control/mpc.h"

#include <ceres/ceres.h>
#include <ceres/tiny_solver.h>

#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <numbers>

#include "common/control/mpc_shared.h"
#include "common/control/problem_backend.h"
#include "common/model/jacobian.h"
#include "common/util/vector_clones.h"

namespace holdfast::control {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// The two back ends that run the Riccati recursion (mpc_riccati.cpp).
bool usesRiccati(SolverBackend b) { return b == SolverBackend::kRiccati || b == SolverBackend::kRiccatiQp; }

inline double scalarPart(double v) { return v; }
template <typename T, int N>
double scalarPart(const ceres::Jet<T, N>& j) {
  return j.a;
}

// Angle difference wrapped to (-pi, pi]; the wrap is piecewise constant, so
// its derivative is that of the difference.
template <typename T>
T wrapped(const T& d) {
  const double k = std::floor((scalarPart(d) + std::numbers::pi) / kTwoPi);
  return d - T(k * kTwoPi);
}

}  // namespace

Eigen::Matrix<double, 12, 12> terminalCostToGo(const Vec6& inertia, const Vec6& linear_drag, const Vec6& kp,
                                               const Vec6& kd, const Vec12& state_weight) {
  Eigen::Matrix<double, 12, 12> t = Eigen::Matrix<double, 12, 12>::Zero();
  for (int i = 0; i < 6; ++i) {
    if (!(kp(i) > 0.0) || !(inertia(i) > 0.0)) continue;
    const double a = -kp(i) / inertia(i), b = -(kd(i) + linear_drag(i)) / inertia(i);
    if (!(b < 0.0)) continue;
    const double q1 = state_weight(i), q2 = state_weight(6 + i);
    const double p12 = -q1 / (2.0 * a);
    const double p22 = (-0.5 * q2 - p12) / b;
    const double p11 = -a * p22 - b * p12;
    const double det = p11 * p22 - p12 * p12;
    if (!(p11 > 0.0) || !(det > 0.0)) continue;
    // Upper Cholesky factor of [[p11, p12], [p12, p22]] on (e_i, eta_dot_i).
    const double l11 = std::sqrt(p11);
    t(2 * i, i) = l11;
    t(2 * i, 6 + i) = p12 / l11;
    t(2 * i + 1, 6 + i) = std::sqrt(det / p11);
  }
  return t;
}

HOLDFAST_VECTOR_CLONES bool Mpc::Shared::rollout(double const* const* params, double* residuals, bool want_j,
                                                  Pass pass) const {
  const Shared& s = *this;
  const int n = s.n, nh = s.horizon, sub = s.opt->substeps;
  const double h = s.opt->sample_period_s / sub;
  const bool reuse = pass == Pass::kFromRecord && want_j && recorded;
  const bool keep = pass == Pass::kRecord && !want_j;
  if (keep || reuse) {
    stages.resize(static_cast<size_t>(nh * sub));
    ends.resize(static_cast<size_t>(nh));
  }
  if (!reuse) recorded = false;
  State x = s.in.x0;
  model::ThrustVec u(n);
  for (int k = 0; k < nh; ++k) {
    s.stageThrust(params, k, &u);
    model::Rk4Stages* st = keep || reuse ? &stages[static_cast<size_t>(k * sub)] : nullptr;
    // Stage k's phi and gamma from its substeps' (`substep(q, &phi, &gamma)`
    // gives substep q's): one RK4 step, or the chain of `sub` of them.
    const auto linearise = [&](auto&& substep) {
      model::Mat12& phi_k = s.phi[static_cast<size_t>(k)];
      model::Mat12xN& gamma_k = s.gamma[static_cast<size_t>(k)];
      if (sub == 1) {
        substep(0, &phi_k, &gamma_k);
        return;
      }
      phi_k.setIdentity();
      gamma_k.setZero(12, n);
      for (int q = 0; q < sub; ++q) {
        model::Mat12 phi;
        model::Mat12xN gamma;
        substep(q, &phi, &gamma);
        for (int c = 0; c < n; ++c) gamma_k.col(c) = phi * State(gamma_k.col(c)) + gamma.col(c);
        phi_k = phi * phi_k;
      }
    };
    if (reuse) {
      // The recorded trial: its Jacobians only (the states are its own).
      linearise([&](int q, model::Mat12* phi, model::Mat12xN* gamma) {
        model::rk4Jacobians(*s.model, s.in.s, st[q], h, phi, gamma);
      });
      x = ends[static_cast<size_t>(k)];
    } else if (want_j) {
      linearise([&](int, model::Mat12* phi, model::Mat12xN* gamma) {
        x = model::rk4StepWithJacobians(*s.model, s.in.s, x, u, s.in.tau_e_body, h, phi, gamma);
      });
    } else if (keep) {
      for (int q = 0; q < sub; ++q) x = model::rk4Step(*s.model, s.in.s, x, u, s.in.tau_e_body, h, &st[q]);
      ends[static_cast<size_t>(k)] = x;
    } else {
      for (int q = 0; q < sub; ++q) {
        x = model::rk4StepWithJacobians(*s.model, s.in.s, x, u, s.in.tau_e_body, h, nullptr, nullptr);
      }
    }
    if (!x.allFinite()) return false;  // a wild trial step: the solver shrinks the region
    const State e = s.errorOf(x, k);
    Eigen::Map<State>(residuals + 12 * k) = s.sqrt_q.cwiseProduct(e);
    if (k + 1 == nh) {
      if (!s.cost_to_go) {
        Eigen::Map<State>(residuals + 12 * nh) = s.sqrt_z.cwiseProduct(e);
        if (want_j) s.terminal_g = s.sqrt_z.asDiagonal();
      } else {
        // r_T = T (e, eta_dot): d/dx_N = T [[I, 0], [d eta_dot / dx]].
        State z;
        z << e.head<6>(), model::etaDot<double>(s.model->kinematics, x.head<6>(), x.tail<6>());
        Eigen::Map<State>(residuals + 12 * nh) = s.terminal * z;
        if (want_j) {
          // T dz with dz = [[I, 0], [d eta_dot / dx]]: over dz's nonzero
          // terms only, each sum in the order of k as Eigen's GEMM takes it
          // for the dense product (the same values; 3 % of a solve's
          // instructions went to that GEMM, issue #14).
          const Eigen::Matrix<double, 6, 12> de = model::stateJacobian(*s.model, x).topRows<6>();
          model::Mat12 g;
          for (int j = 0; j < 12; ++j) {
            for (int i = 0; i < 12; ++i) {
              double v = j < 6 ? s.terminal(i, j) : 0.0;
              for (int k = 0; k < 6; ++k) v += s.terminal(i, 6 + k) * de(k, j);
              g(i, j) = v;
            }
          }
          s.terminal_g = g;
        }
      }
    }
  }
  if (keep) recorded = true;
  return true;
}

namespace {

// The state residuals of the whole horizon, with analytic sensitivities:
// x_{k+1} = F(x_k, u_k), dx_m/du_j = Phi_{m-1} ... Phi_{j+1} Gamma_j.
class RolloutCost final : public ceres::CostFunction {
 public:
  explicit RolloutCost(const Mpc::Shared* sh) : sh_(sh) {}
  void init(int horizon, int n) {
    set_num_residuals(12 * (horizon + 1));
    for (int k = 0; k < horizon; ++k) mutable_parameter_block_sizes()->push_back(n);
  }

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const Mpc::Shared& s = *sh_;
    const int n = s.n, nh = s.horizon;
    const bool want_j = jacobians != nullptr;
    if (!s.rollout(params, residuals, want_j)) return false;
    if (!want_j) return true;
    const int rows = 12 * (nh + 1);
    for (int j = 0; j < nh; ++j) {
      if (jacobians[j] == nullptr) continue;
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> jac(jacobians[j], rows, n);
      jac.topRows(12 * (j)).setZero();
      // dx_m/du_j column by column (fixed-size products). With the lag u_j
      // acts on every later stage: d_m = Phi_{m-1} d_{m-1} + c_{m-1,j} Gamma_{m-1}.
      for (int c = 0; c < n; ++c) {
        State d = s.lag ? State(s.lag_c(j, j) * s.gamma[static_cast<size_t>(j)].col(c))
                        : State(s.gamma[static_cast<size_t>(j)].col(c));  // dx_{j+1}/du_j
        for (int m = j + 1; m <= nh; ++m) {
          if (m > j + 1) {
            d = s.phi[static_cast<size_t>(m - 1)] * d;
            if (s.lag) d += s.lag_c(m - 1, j) * s.gamma[static_cast<size_t>(m - 1)].col(c);
          }
          jac.block(12 * (m - 1), c, 12, 1) = s.sqrt_q.cwiseProduct(d);
          if (m == nh) jac.block(12 * nh, c, 12, 1) = s.cost_to_go ? State(s.terminal_g * d) : State(s.sqrt_z.cwiseProduct(d));
        }
      }
    }
    return true;
  }

 private:
  const Mpc::Shared* sh_;
};

// The same residuals by automatic differentiation through the whole rollout
// (the naive formulation; kept to measure against).
struct RolloutFunctor {
  const Mpc::Shared* sh;
  template <typename T>
  bool operator()(T const* const* params, T* residuals) const {
    const Mpc::Shared& s = *sh;
    const int n = s.n, nh = s.horizon, sub = s.opt->substeps;
    const T h = T(s.opt->sample_period_s / sub);
    model::StateT<T> x = s.in.x0.cast<T>();
    Eigen::Matrix<T, Eigen::Dynamic, 1, 0, model::kMaxThrusters, 1> u;
    for (int k = 0; k < nh; ++k) {
      s.stageThrust(params, k, &u);
      model::Vec6T<T> tau = s.in.tau_e_body.cast<T>();
      for (int i = 0; i < n; ++i) tau += s.in.s.col(i).cast<T>() * u(i);
      const auto f = [&](const model::StateT<T>& xs) { return model::derivative<T>(*s.model, xs, tau); };
      for (int q = 0; q < sub; ++q) {
        const model::StateT<T> k1 = f(x);
        const model::StateT<T> k2 = f(model::StateT<T>(x + (h / T(2)) * k1));
        const model::StateT<T> k3 = f(model::StateT<T>(x + (h / T(2)) * k2));
        const model::StateT<T> k4 = f(model::StateT<T>(x + h * k3));
        x = x + (h / T(6)) * (k1 + T(2) * k2 + T(2) * k3 + k4);
      }
      model::StateT<T> e = x;
      const Vec6& ref = s.refAfter(k);
      for (int i = 0; i < 6; ++i) e(i) = x(i) - T(ref(i));
      for (int i = 3; i < 6; ++i) e(i) = wrapped(e(i));
      for (int i = 0; i < 12; ++i) {
        if (!std::isfinite(scalarPart(e(i)))) return false;
        residuals[12 * k + i] = T(s.sqrt_q(i)) * e(i);
        if (k + 1 == nh && !s.cost_to_go) residuals[12 * nh + i] = T(s.sqrt_z(i)) * e(i);
      }
      if (k + 1 == nh && s.cost_to_go) {
        model::StateT<T> z;
        z << e.template head<6>(),
            model::etaDot<T>(s.model->kinematics, model::Vec6T<T>(x.template head<6>()),
                             model::Vec6T<T>(x.template tail<6>()));
        for (int i = 0; i < 12; ++i) {
          T acc = T(0);
          for (int c = 0; c < 12; ++c) acc += T(s.terminal(i, c)) * z(c);
          residuals[12 * nh + i] = acc;
        }
      }
    }
    return true;
  }
};

// Effort sqrt(mu Y) u_k and, with penalty bounds, the box (17) with back-off.
class StageCost final : public ceres::CostFunction {
 public:
  StageCost(const Mpc::Shared* sh, bool bounds) : sh_(sh), bounds_(bounds) {
    set_num_residuals(bounds ? 2 * sh->n : sh->n);
    mutable_parameter_block_sizes()->push_back(sh->n);
  }
  bool Evaluate(double const* const* params, double* r, double** jac) const override {
    const Mpc::Shared& s = *sh_;
    const int n = s.n;
    const double* u = params[0];
    double* j = jac != nullptr ? jac[0] : nullptr;
    if (j != nullptr) std::fill(j, j + num_residuals() * n, 0.0);
    for (int i = 0; i < n; ++i) {
      r[i] = s.sqrt_y * u[i];
      if (j != nullptr) j[i * n + i] = s.sqrt_y;
      if (!bounds_) continue;
      const double lo = s.in.lower(i), hi = s.in.upper(i);
      const double back = std::min(s.opt->bound_backoff_n, 0.25 * (hi - lo));
      double excess = 0.0;
      if (u[i] > hi - back) excess = u[i] - (hi - back);
      if (u[i] < lo + back) excess = u[i] - (lo + back);
      if (lo >= hi) excess = u[i] - lo;  // a failed thruster: pulled to zero
      r[n + i] = s.sqrt_wb * excess;
      if (j != nullptr && excess != 0.0) j[(n + i) * n + i] = s.sqrt_wb;
    }
    return true;
  }

 private:
  const Mpc::Shared* sh_;
  bool bounds_;
};

// (18) on the first move: the signed distance of u0 to the hyperplane
// a^T (u - u_omega) = 0, penalised when it is above -backoff.
class ContractionCost final : public ceres::CostFunction {
 public:
  explicit ContractionCost(const Mpc::Shared* sh) : sh_(sh) {
    set_num_residuals(static_cast<int>(sh->rows.size()));
    mutable_parameter_block_sizes()->push_back(sh->n);
  }
  bool Evaluate(double const* const* params, double* r, double** jac) const override {
    const Mpc::Shared& s = *sh_;
    for (size_t row = 0; row < s.rows.size(); ++row) {
      evaluateRow(s.rows[row], params[0], r + row, jac != nullptr ? jac[0] + row * static_cast<size_t>(s.n) : nullptr);
    }
    return true;
  }

 private:
  void evaluateRow(const Mpc::Shared::ContractionRow& c, const double* u, double* r, double* j) const {
    const Mpc::Shared& s = *sh_;
    if (j != nullptr) std::fill(j, j + s.n, 0.0);
    r[0] = 0.0;
    if (!c.active) return;  // nu = 0: (18) is vacuous (paper E12)
    double dist = -c.a_dot_uomega;
    for (int i = 0; i < s.n; ++i) dist += c.a_unit(i) * u[i];
    const double v = dist + c.backoff;
    // A smooth hinge (softplus of width w): a kink here makes Levenberg-
    // Marquardt oscillate across the hyperplane, and (18)'s hyperplane turns
    // with nu at every sample. w = 0 is the plain max(0, v).
    const double w = s.opt->contraction_smoothing_n;
    double h = 0.0, dh = 0.0;
    if (w > 0.0) {
      const double z = v / w;
      h = z > 30.0 ? v : w * std::log1p(std::exp(z));
      dh = z > 30.0 ? 1.0 : 1.0 / (1.0 + std::exp(-z));
    } else if (v > 0.0) {
      h = v;
      dh = 1.0;
    }
    r[0] = s.sqrt_wc * h;
    if (j != nullptr && dh != 0.0) {
      for (int i = 0; i < s.n; ++i) j[i] = s.sqrt_wc * dh * c.a_unit(i);
    }
  }

  const Mpc::Shared* sh_;
};

}  // namespace

// TinySolver needs one function with every residual and a column-major
// Jacobian; it evaluates the same cost functions the ceres::Problem holds.
struct Mpc::Tiny {
  struct Function {
    using Scalar = double;
    enum { NUM_RESIDUALS = Eigen::Dynamic, NUM_PARAMETERS = Eigen::Dynamic };
    const Mpc* mpc = nullptr;
    const std::atomic<bool>* abort = nullptr;
    int residuals = 0;
    int parameters = 0;
    mutable std::vector<double> block_jacobian;
    mutable std::vector<double*> jac_ptrs;
    mutable std::vector<const double*> param_ptrs;
    mutable std::vector<double> u_sat, du_dz;  // BoundHandling::kSaturation
    mutable int jacobians = 0;  // evaluations with the Jacobian: one per accepted step, plus the first
    int NumResiduals() const { return residuals; }
    int NumParameters() const { return parameters; }
    bool operator()(const double* x, double* r, double* jac) const;
  };
  Function fn;
  ceres::TinySolver<Function> solver;
  Eigen::VectorXd x;
};

bool Mpc::Tiny::Function::operator()(const double* x_in, double* r, double* jac) const {
  const double* x = x_in;
  const int n = mpc->n_;
  const auto fail = [&] {
    // TinySolver ignores the return value of trial evaluations: make the
    // step's cost huge so that it is rejected.
    std::fill(r, r + residuals, 1e100);
    return false;
  };
  if (abort != nullptr && abort->load(std::memory_order_relaxed)) return fail();
  if (jac != nullptr) {
    ++jacobians;
    std::fill(jac, jac + static_cast<size_t>(residuals) * parameters, 0.0);
  }
  const bool sat = mpc->options_.bounds == BoundHandling::kSaturation;
  if (sat) {
    // u = c + h tanh(z): the box can never be left.
    const MpcInput& in = mpc->shared_->in;
    for (int k = 0; k < parameters; ++k) {
      const int i = k % n;
      const double c = 0.5 * (in.upper(i) + in.lower(i)), h = 0.5 * (in.upper(i) - in.lower(i));
      const double th = std::tanh(x[k]);
      u_sat[static_cast<size_t>(k)] = c + h * th;
      du_dz[static_cast<size_t>(k)] = h * (1.0 - th * th);
    }
    x = u_sat.data();
  }
  int row = 0;
  for (size_t c = 0; c < mpc->costs_.size(); ++c) {
    const ceres::CostFunction& cf = *mpc->costs_[c];
    const std::vector<int>& blocks = mpc->cost_blocks_[c];
    const int m = cf.num_residuals();
    param_ptrs.resize(blocks.size());
    jac_ptrs.resize(blocks.size());
    for (size_t b = 0; b < blocks.size(); ++b) {
      param_ptrs[b] = x + blocks[b] * n;
      jac_ptrs[b] = jac != nullptr ? block_jacobian.data() + b * static_cast<size_t>(m * n) : nullptr;
    }
    if (!cf.Evaluate(param_ptrs.data(), r + row, jac != nullptr ? jac_ptrs.data() : nullptr)) return fail();
    if (jac != nullptr) {
      for (size_t b = 0; b < blocks.size(); ++b) {
        const double* jb = jac_ptrs[b];  // row-major m x n
        for (int i = 0; i < m; ++i) {
          for (int k = 0; k < n; ++k) {
            const size_t col = static_cast<size_t>(blocks[b] * n + k);
            jac[col * residuals + row + i] = sat ? jb[i * n + k] * du_dz[col] : jb[i * n + k];
          }
        }
      }
    }
    row += m;
  }
  for (int i = 0; i < residuals; ++i) {
    if (!std::isfinite(r[i])) return fail();
  }
  return true;
}

Mpc::Mpc(model::VehicleParams model, int thrusters, MpcOptions options)
    : model_(std::move(model)), n_(thrusters), options_(options), shared_(std::make_unique<Shared>()) {
  if (n_ < 1 || n_ > model::kMaxThrusters || options_.horizon < 1 || options_.substeps < 1) {
    throw std::invalid_argument("Mpc: thrusters 1..16, horizon >= 1, substeps >= 1");
  }
  if (usesRiccati(options_.backend) &&
      (options_.bounds != BoundHandling::kPenalty || options_.derivatives != Derivatives::kAnalytic)) {
    throw std::invalid_argument("Mpc: the Riccati solver needs penalty bounds and analytic derivatives");
  }
  if (options_.bounds == BoundHandling::kCeresBounds) options_.backend = SolverBackend::kProblem;
  if (options_.bounds == BoundHandling::kSaturation) options_.backend = SolverBackend::kTiny;
  const int nh = options_.horizon;
  plan_.assign(static_cast<size_t>(nh * n_), 0.0);
  Shared& s = *shared_;
  s.model = &model_;
  s.opt = &options_;
  s.n = n_;
  s.horizon = nh;
  s.sqrt_q = (options_.sample_period_s * options_.state_weight).cwiseSqrt();  // (14): integral over mu
  s.sqrt_z = options_.terminal_weight.cwiseSqrt();
  s.cost_to_go = options_.terminal_cost_to_go;
  s.terminal = options_.terminal_factor;
  s.sqrt_q0 = s.sqrt_q;
  s.sqrt_z0 = s.sqrt_z;
  s.terminal0 = s.terminal;
  s.sqrt_y = std::sqrt(options_.sample_period_s * options_.input_weight);
  s.sqrt_wb = std::sqrt(options_.bound_penalty_weight);
  s.sqrt_wc = std::sqrt(options_.contraction_penalty_weight);
  s.rows.assign(options_.contraction_form == ContractionForm::kPerAxis ? 6 : 1, Shared::ContractionRow{});
  for (auto& row : s.rows) row.a_unit = model::ThrustVec::Zero(n_);
  s.phi.assign(static_cast<size_t>(nh), model::Mat12::Identity());
  if (options_.thruster_time_constant_s > 0.0) {
    // Over a stage of length mu a command u held from thrust T gives the
    // mean thrust alpha T + (1 - alpha) u and ends at beta T + (1 - beta) u.
    s.lag_over_stage = ThrusterLag::over(options_.sample_period_s, options_.thruster_time_constant_s);
    const double beta = s.lag_over_stage.beta, alpha = s.lag_over_stage.alpha;
    s.lag = true;
    s.lag_c = Eigen::MatrixXd::Zero(nh, nh);
    s.lag_a = Eigen::VectorXd::Zero(nh);
    for (int k = 0; k < nh; ++k) {
      s.lag_a(k) = alpha * std::pow(beta, k);
      s.lag_c(k, k) = 1.0 - alpha;
      for (int j = 0; j < k; ++j) s.lag_c(k, j) = alpha * (1.0 - beta) * std::pow(beta, k - 1 - j);
    }
  }
  s.gamma.assign(static_cast<size_t>(nh), model::Mat12xN::Zero(12, n_));
  s.in.u_omega = model::ThrustVec::Zero(n_);
  s.in.lower = model::ThrustVec::Zero(n_);
  s.in.upper = model::ThrustVec::Zero(n_);
  s.in.s = model::AllocMatrix::Zero(6, n_);

  // The residual blocks, once.
  std::vector<int> all(static_cast<size_t>(nh));
  for (int k = 0; k < nh; ++k) all[static_cast<size_t>(k)] = k;
  if (options_.derivatives == Derivatives::kAnalytic) {
    auto rollout = std::make_unique<RolloutCost>(shared_.get());
    rollout->init(nh, n_);
    costs_.push_back(std::move(rollout));
  } else {
    auto rollout = std::make_unique<ceres::DynamicAutoDiffCostFunction<RolloutFunctor, 6>>(
        new RolloutFunctor{shared_.get()});
    for (int k = 0; k < nh; ++k) rollout->AddParameterBlock(n_);
    rollout->SetNumResiduals(12 * (nh + 1));
    costs_.push_back(std::move(rollout));
  }
  cost_blocks_.push_back(all);
  const bool penalty = options_.bounds == BoundHandling::kPenalty;  // saturation needs none
  for (int k = 0; k < nh; ++k) {
    costs_.push_back(std::make_unique<StageCost>(shared_.get(), penalty));
    cost_blocks_.push_back({k});
  }
  // With (18) in every step (kRiccatiQp) its penalty is not needed: it is
  // zero outside the back-off and only curves the cost inside it.
  if (options_.contraction && options_.backend != SolverBackend::kRiccatiQp) {
    costs_.push_back(std::make_unique<ContractionCost>(shared_.get()));
    cost_blocks_.push_back({0});
  }

  if (options_.backend == SolverBackend::kProblem) {
    problem_ = makeProblemBackend();  // the module (problem_backend.h)
    for (size_t c = 0; c < costs_.size(); ++c) {
      std::vector<double*> blocks;
      for (int k : cost_blocks_[c]) blocks.push_back(plan_.data() + k * n_);
      problem_->addResidualBlock(costs_[c].get(), blocks);
    }
  } else {
    tiny_ = std::make_unique<Tiny>();
    tiny_->fn.mpc = this;
    int rows = 0;
    size_t scratch = 0;
    for (const auto& c : costs_) {
      rows += c->num_residuals();
      scratch = std::max(scratch, static_cast<size_t>(c->num_residuals() * n_) * c->parameter_block_sizes().size());
    }
    tiny_->fn.residuals = rows;
    tiny_->fn.parameters = nh * n_;
    tiny_->fn.block_jacobian.assign(scratch, 0.0);
    tiny_->fn.u_sat.assign(static_cast<size_t>(nh * n_), 0.0);
    tiny_->fn.du_dz.assign(static_cast<size_t>(nh * n_), 0.0);
    tiny_->x = Eigen::VectorXd::Zero(nh * n_);
  }
  if (usesRiccati(options_.backend)) makeRiccati();
}

Mpc::~Mpc() = default;

ThrustVec Mpc::firstMove() const {
  ThrustVec u(n_);
  for (int i = 0; i < n_; ++i) u(i) = plan_[static_cast<size_t>(i)];
  return u;
}

void Mpc::shiftWarmStart() {
  const size_t n = static_cast<size_t>(n_);
  std::copy(plan_.begin() + static_cast<long>(n), plan_.end(), plan_.begin());  // drop the applied move
  // The last stage keeps its value (repeated).
}

void Mpc::setWarmStart(const ThrustVec& u) {
  for (int k = 0; k < options_.horizon; ++k) {
    for (int i = 0; i < n_; ++i) plan_[static_cast<size_t>(k * n_ + i)] = u(i);
  }
}

void Mpc::prepare(const MpcInput& input) {
  Shared& s = *shared_;
  s.in = input;
  for (int i = 0; i < 6; ++i) {
    const double w = std::sqrt(std::clamp(input.axis_share(i), 0.0, 1.0));
    s.sqrt_q(i) = w * s.sqrt_q0(i);
    s.sqrt_q(6 + i) = w * s.sqrt_q0(6 + i);
    s.sqrt_z(i) = w * s.sqrt_z0(i);
    s.sqrt_z(6 + i) = w * s.sqrt_z0(6 + i);
    s.terminal.row(2 * i) = w * s.terminal0.row(2 * i);
    s.terminal.row(2 * i + 1) = w * s.terminal0.row(2 * i + 1);
  }
  // (18) reduces to a^T (u0 - u_omega) <= 0 with a = S^T nu (paper E12); per
  // axis, a_i = nu_i S_i^T (row i of S).
  const Vec6 nu = input.x0.tail<6>();
  const bool per_axis = s.rows.size() == 6;
  const double tol = options_.contraction_tolerance_w / static_cast<double>(s.rows.size());
  s.contraction_active = false;
  for (size_t r = 0; r < s.rows.size(); ++r) {
    Shared::ContractionRow& c = s.rows[r];
    const model::ThrustVec a = per_axis ? model::ThrustVec(nu(static_cast<Eigen::Index>(r)) *
                                                           input.s.row(static_cast<Eigen::Index>(r)).transpose())
                                        : model::ThrustVec(input.s.transpose() * nu);
    const double an = a.norm();
    // With a tolerance eps (W) the hyperplane moves eps/|a| N out from
    // u_omega: near rest (|a| -> 0) the relaxed (18) stops binding instead of
    // flipping its half-space with the sign of nu (paper E17).
    const double offset = an > 0.0 ? tol / an : 0.0;
    c.active = options_.contraction && an > 1e-300 && offset < 1e6;
    c.a_unit = c.active ? model::ThrustVec(a / an) : model::ThrustVec::Zero(n_);
    c.a_dot_uomega = c.a_unit.dot(input.u_omega) + (c.active ? offset : 0.0);
    // Room between the hyperplane and the far side of the (backed-off) box
    // along a: when the secondary law already brakes with all it has, the
    // back-off must shrink or no first move could satisfy the penalty.
    double slack = c.active ? offset : 0.0;
    for (int i = 0; i < n_; ++i) {
      const double back = std::min(options_.bound_backoff_n, 0.25 * (input.upper(i) - input.lower(i)));
      const double lo = input.lower(i) + back, hi = input.upper(i) - back;
      slack += c.a_unit(i) * input.u_omega(i) - std::min(c.a_unit(i) * lo, c.a_unit(i) * hi);
    }
    // Per axis the rows must hold together: u_omega itself (which satisfies
    // every row) must keep a margin, so the back-off is at most half the offset.
    c.backoff = std::clamp(0.5 * (per_axis ? std::min(slack, offset) : slack), 0.0, options_.contraction_backoff_n);
    s.contraction_active = s.contraction_active || c.active;
  }
}

MpcSummary Mpc::solve(const MpcInput& input, const std::atomic<bool>* abort) {
  prepare(input);
  makePlanFeasible();
  MpcSummary out;
  switch (options_.backend) {
    case SolverBackend::kTiny: out = solveTiny(abort); break;
    case SolverBackend::kRiccati:
    case SolverBackend::kRiccatiQp: out = solveRiccati(abort); break;
    case SolverBackend::kProblem: out = solveProblem(abort); break;
  }
  // The solution leaves the same way the warm start came in: every move in
  // the backed-off box, the first move blended toward u_omega until (18)
  // holds. The penalties let the optimum sit a little outside both (their
  // price); without this the controller's exact check refuses such a first
  // move and applies all of u_omega instead (docs/controllers.md).
  if (out.usable && options_.restore_feasibility) out.feasibility_shift_n = makePlanFeasible();
  return out;
}

std::vector<Mpc::HalfSpace> Mpc::contractionHalfSpaces(const MpcInput& input) {
  prepare(input);
  std::vector<HalfSpace> out;
  for (const Shared::ContractionRow& c : shared_->rows) {
    if (c.active) out.push_back({c.a_unit, c.a_dot_uomega});
  }
  return out;
}

bool Mpc::evaluate(const MpcInput& input, Eigen::VectorXd* residuals, Eigen::MatrixXd* jacobian) {
  prepare(input);
  Tiny::Function fn;
  fn.mpc = this;
  size_t scratch = 0;
  for (const auto& c : costs_) {
    fn.residuals += c->num_residuals();
    scratch = std::max(scratch, static_cast<size_t>(c->num_residuals() * n_) * c->parameter_block_sizes().size());
  }
  fn.parameters = options_.horizon * n_;
  fn.block_jacobian.assign(scratch, 0.0);
  fn.u_sat.assign(plan_.size(), 0.0);
  fn.du_dz.assign(plan_.size(), 0.0);
  residuals->resize(fn.residuals);
  jacobian->resize(fn.residuals, fn.parameters);
  if (options_.bounds == BoundHandling::kSaturation) {
    return false;  // the plan is in u, the function in z
  }
  return fn(plan_.data(), residuals->data(), jacobian->data());
}

double Mpc::makePlanFeasible() {
  // Every stage inside the backed-off box and the first move on the right
  // side of (18). For the warm start: the penalties start at zero, and LM
  // only has to improve (after the vehicle moves, (18)'s direction is a new
  // one). For the solution: see solve().
  std::vector<double>& before = plan_before_;  // the plan's size: no allocation after the first call
  before = plan_;
  const auto shift = [&] {
    double m = 0.0;
    for (size_t k = 0; k < plan_.size(); ++k) {
      if (std::isfinite(before[k])) m = std::max(m, std::abs(plan_[k] - before[k]));
    }
    return m;
  };
  const Shared& s = *shared_;
  const MpcInput& in = s.in;
  ThrustVec lo(n_), hi(n_);
  for (int i = 0; i < n_; ++i) s.backedOff(i, &lo(i), &hi(i));
  for (size_t k = 0; k < plan_.size(); ++k) {
    const Eigen::Index i = static_cast<Eigen::Index>(k % static_cast<size_t>(n_));
    plan_[k] = std::isfinite(plan_[k]) ? std::clamp(plan_[k], lo(i), hi(i)) : 0.5 * (lo(i) + hi(i));
  }
  if (!s.contraction_active) return shift();
  const ThrustVec v = firstMove();
  if (s.rows.size() > 1) {
    // Per axis: the blend u(t) = u_omega + t (v - u_omega) stays in the box
    // and every row is affine in t; take the largest t <= 1 that satisfies all.
    const ThrustVec uo = in.u_omega.cwiseMax(lo).cwiseMin(hi);
    double t = 1.0;
    for (const auto& c : s.rows) {
      if (!c.active) continue;
      const double at0 = c.a_unit.dot(uo) - c.a_dot_uomega + c.backoff;  // <= 0 by the back-off's choice
      const double slope = c.a_unit.dot(v - uo);
      if (at0 + slope * t > 0.0 && slope > 0.0) t = std::max(0.0, std::min(t, -at0 / slope));
    }
    const ThrustVec u = uo + t * (v - uo);
    for (int i = 0; i < n_; ++i) plan_[static_cast<size_t>(i)] = u(i);
    return shift();
  }
  // Scalar: u(l) = clip(v - l a, box) is monotone in l along a: bisect for
  // the smallest l >= 0 with a^T (u(l) - u_omega) <= -backoff.
  const Shared::ContractionRow& c = s.rows.front();
  const auto at = [&](double l) {
    ThrustVec u(n_);
    for (int i = 0; i < n_; ++i) u(i) = std::clamp(v(i) - l * c.a_unit(i), lo(i), hi(i));
    return u;
  };
  const auto excess = [&](const ThrustVec& u) { return c.a_unit.dot(u) - c.a_dot_uomega + c.backoff; };
  if (excess(at(0.0)) <= 0.0) return shift();
  double l_lo = 0.0, l_hi = 1.0;
  for (int it = 0; it < 60 && excess(at(l_hi)) > 0.0; ++it) l_hi *= 2.0;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (l_lo + l_hi);
    (excess(at(mid)) > 0.0 ? l_lo : l_hi) = mid;
  }
  const ThrustVec u = at(l_hi);
  for (int i = 0; i < n_; ++i) plan_[static_cast<size_t>(i)] = u(i);
  return shift();
}

MpcSummary Mpc::solveTiny(const std::atomic<bool>* abort) {
  Tiny& t = *tiny_;
  t.fn.abort = abort;
  const bool sat = options_.bounds == BoundHandling::kSaturation;
  const MpcInput& in = shared_->in;
  const auto center = [&](size_t k) { return 0.5 * (in.upper(static_cast<Eigen::Index>(k % n_)) + in.lower(static_cast<Eigen::Index>(k % n_))); };
  const auto half = [&](size_t k) { return 0.5 * (in.upper(static_cast<Eigen::Index>(k % n_)) - in.lower(static_cast<Eigen::Index>(k % n_))); };
  for (size_t i = 0; i < plan_.size(); ++i) {
    double v = plan_[i];
    if (sat) v = half(i) > 0.0 ? std::atanh(std::clamp((v - center(i)) / half(i), -0.999, 0.999)) : 0.0;
    t.x(static_cast<Eigen::Index>(i)) = v;
  }
  MpcSummary out;
  // The warm start must evaluate; its cost also scales the (absolute)
  // function tolerance of TinySolver.
  Eigen::VectorXd r0(t.fn.residuals);
  if (!t.fn(t.x.data(), r0.data(), nullptr)) {
    out.termination = "FAILURE (warm start does not evaluate)";
    return out;
  }
  const double cost0 = 0.5 * r0.squaredNorm();
  t.solver.options.max_num_iterations = options_.max_iterations + 1;  // TinySolver counts from 1
  t.solver.options.function_tolerance = options_.function_tolerance * (1.0 + cost0);
  t.solver.options.gradient_tolerance = 1e-10;
  t.solver.options.parameter_tolerance = 1e-10;
  t.solver.options.initial_trust_region_radius = options_.initial_trust_region_radius;
  t.fn.jacobians = 0;
  const auto& sum = t.solver.Solve(t.fn, &t.x);
  out.iterations = sum.iterations;
  out.accepted_steps = std::max(0, t.fn.jacobians - 1);
  out.initial_cost = sum.initial_cost;
  out.cost = sum.final_cost;
  switch (sum.status) {
    case ceres::TinySolver<Tiny::Function>::GRADIENT_TOO_SMALL: out.termination = "CONVERGENCE (gradient)"; break;
    case ceres::TinySolver<Tiny::Function>::RELATIVE_STEP_SIZE_TOO_SMALL: out.termination = "CONVERGENCE (step)"; break;
    case ceres::TinySolver<Tiny::Function>::COST_TOO_SMALL: out.termination = "CONVERGENCE (cost)"; break;
    case ceres::TinySolver<Tiny::Function>::COST_CHANGE_TOO_SMALL: out.termination = "CONVERGENCE (cost change)"; break;
    case ceres::TinySolver<Tiny::Function>::HIT_MAX_ITERATIONS: out.termination = "NO_CONVERGENCE"; break;
  }
  out.aborted = abort != nullptr && abort->load();
  out.usable = !out.aborted && std::isfinite(sum.final_cost) && sum.final_cost < 1e90 && t.x.allFinite();
  if (out.usable) {
    for (size_t i = 0; i < plan_.size(); ++i) {
      const double v = t.x(static_cast<Eigen::Index>(i));
      plan_[i] = sat ? center(i) + half(i) * std::tanh(v) : v;
    }
  }
  return out;
}

MpcSummary Mpc::solveProblem(const std::atomic<bool>* abort) {
  const MpcInput& input = shared_->in;
  const int nh = options_.horizon;
  if (options_.bounds == BoundHandling::kCeresBounds) {
    for (int k = 0; k < nh; ++k) {
      double* block = plan_.data() + k * n_;
      for (int i = 0; i < n_; ++i) {
        block[i] = std::clamp(block[i], input.lower(i), input.upper(i));  // Ceres needs a feasible start
        problem_->setBounds(block, i, input.lower(i), input.upper(i));
      }
    }
  }
  ProblemSolveOptions so;
  so.normal_cholesky = options_.normal_cholesky;
  so.initial_trust_region_radius = options_.initial_trust_region_radius;
  so.max_iterations = options_.max_iterations;
  so.max_solver_time_s = options_.max_solver_time_s;
  so.function_tolerance = options_.function_tolerance;
  so.progress_to_stdout = std::getenv("HOLDFAST_MPC_DEBUG") != nullptr;
  return problem_->solve(so, abort);
}

}  // namespace holdfast::control
