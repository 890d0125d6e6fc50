#include "tests/bench/ipopt_peer.h"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <cmath>

namespace holdfast::bench {

const char* const kIpoptOptions =
    "tol 1e-6; hessian_approximation limited-memory; linear_solver mumps; "
    "start: the same shifted previous plan as Holdfast's (primal only, warm_start_init_point no); "
    "gradient: the same analytic RK4 sensitivities (J^T r); everything else IPOPT 3.11.9's defaults; print_level 0";

namespace {

using Ipopt::Index;
using Ipopt::Number;

// min 1/2 |r(u)|^2  s.t.  lower <= u <= upper,  normal_r^T u_0 <= offset_r.
class Nlp final : public Ipopt::TNLP {
 public:
  Nlp(control::Mpc* cost, const control::MpcInput* in, std::vector<control::Mpc::HalfSpace> rows,
      const std::vector<double>* start, int thrusters)
      : cost_(cost), in_(in), rows_(std::move(rows)), start_(start), n_(thrusters) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = static_cast<Index>(start_->size());
    m = static_cast<Index>(rows_.size());
    nnz_jac_g = m * n_;
    nnz_h_lag = 0;  // limited-memory Hessian
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    for (Index k = 0; k < n; ++k) {
      x_l[k] = in_->lower(k % n_);
      x_u[k] = in_->upper(k % n_);
    }
    for (Index r = 0; r < m; ++r) {
      g_l[r] = -2e19;  // IPOPT's -infinity
      g_u[r] = rows_[static_cast<size_t>(r)].offset;
    }
    return true;
  }
  bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    std::copy(start_->begin(), start_->begin() + n, x);
    return true;
  }
  bool eval_f(Index n, const Number* x, bool new_x, Number& f) override {
    if (!at(n, x, new_x)) return false;
    f = 0.5 * r_.squaredNorm();
    return true;
  }
  bool eval_grad_f(Index n, const Number* x, bool new_x, Number* g) override {
    if (!at(n, x, new_x)) return false;
    Eigen::Map<Eigen::VectorXd>(g, n) = j_.transpose() * r_;
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    for (Index r = 0; r < m; ++r) {
      double v = 0.0;
      for (int i = 0; i < n_; ++i) v += rows_[static_cast<size_t>(r)].normal(i) * x[i];
      g[r] = v;
    }
    return true;
  }
  bool eval_jac_g(Index, const Number*, bool, Index m, Index, Index* row, Index* col, Number* values) override {
    Index e = 0;
    for (Index r = 0; r < m; ++r) {
      for (int i = 0; i < n_; ++i, ++e) {
        if (values == nullptr) {
          row[e] = r;
          col[e] = i;
        } else {
          values[e] = rows_[static_cast<size_t>(r)].normal(i);
        }
      }
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number obj, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    solution.assign(x, x + n);
    objective = obj;
  }

  std::vector<double> solution;
  double objective = 0.0;

 private:
  // Residuals and Jacobian at x, once per point (IPOPT asks for f and its
  // gradient at the same x; its new_x flag may have been spent on eval_g).
  bool at(Index n, const Number* x, bool) {
    if (valid_ && std::equal(x, x + n, x_.begin())) return true;
    x_.assign(x, x + n);
    cost_->setPlan(x_);
    valid_ = cost_->evaluate(*in_, &r_, &j_) && r_.allFinite();
    return valid_;
  }
  control::Mpc* cost_;
  const control::MpcInput* in_;
  std::vector<control::Mpc::HalfSpace> rows_;
  const std::vector<double>* start_;
  int n_;
  Eigen::VectorXd r_;
  Eigen::MatrixXd j_;
  std::vector<double> x_;
  bool valid_ = false;
};

// Holdfast's options without the penalties: the common cost.
control::MpcOptions plainCost(control::MpcOptions o) {
  o.contraction = false;
  o.bound_penalty_weight = 0.0;
  o.bounds = control::BoundHandling::kPenalty;
  o.derivatives = control::Derivatives::kAnalytic;
  o.backend = control::SolverBackend::kTiny;
  return o;
}

}  // namespace

struct IpoptPeer::Impl {
  Impl(const model::VehicleParams& model, int thrusters, const control::MpcOptions& o)
      : n(thrusters), cost(model, thrusters, plainCost(o)), rows(model, thrusters, o), app(IpoptApplicationFactory()) {
    app->Options()->SetNumericValue("tol", 1e-6);
    app->Options()->SetStringValue("hessian_approximation", "limited-memory");
    app->Options()->SetStringValue("linear_solver", "mumps");
    app->Options()->SetStringValue("warm_start_init_point", "no");
    app->Options()->SetIntegerValue("print_level", 0);
    app->Options()->SetStringValue("sb", "yes");
    if (app->Initialize() != Ipopt::Solve_Succeeded) throw std::runtime_error("IPOPT: Initialize failed");
  }
  int n;
  control::Mpc cost;  // the common cost (no penalties)
  control::Mpc rows;  // Holdfast's own options: its (18) half-spaces
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
};

IpoptPeer::IpoptPeer(const model::VehicleParams& model, int thrusters, control::MpcOptions options)
    : impl_(std::make_unique<Impl>(model, thrusters, options)) {}

IpoptPeer::~IpoptPeer() = default;

IpoptPeer::Result IpoptPeer::solve(const control::MpcInput& in, const std::vector<double>& start) {
  Ipopt::SmartPtr<Nlp> nlp = new Nlp(&impl_->cost, &in, impl_->rows.contractionHalfSpaces(in), &start, impl_->n);
  const Ipopt::ApplicationReturnStatus st = impl_->app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
  Result r;
  r.ok = st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level;
  r.status = std::to_string(static_cast<int>(st));
  if (Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = impl_->app->Statistics(); Ipopt::IsValid(stats)) {
    r.iterations = stats->IterationCount();
  }
  r.plan = nlp->solution.empty() ? start : nlp->solution;
  r.cost = cost(in, r.plan);
  return r;
}

double IpoptPeer::cost(const control::MpcInput& in, const std::vector<double>& plan) {
  Eigen::VectorXd r;
  Eigen::MatrixXd j;
  impl_->cost.setPlan(plan);
  if (!impl_->cost.evaluate(in, &r, &j)) return std::numeric_limits<double>::infinity();
  return 0.5 * r.squaredNorm();
}

IpoptPeer::Violation IpoptPeer::violation(const control::MpcInput& in, const std::vector<double>& plan) {
  const size_t n = static_cast<size_t>(impl_->n);
  Violation v;
  for (size_t k = 0; k < plan.size(); ++k) {
    const Eigen::Index i = static_cast<Eigen::Index>(k % n);
    double& worst = k < n ? v.box_first : v.box_later;
    worst = std::max({worst, plan[k] - in.upper(i), in.lower(i) - plan[k]});
  }
  for (const control::Mpc::HalfSpace& h : impl_->rows.contractionHalfSpaces(in)) {
    double d = -h.offset;
    for (size_t i = 0; i < n; ++i) d += h.normal(static_cast<Eigen::Index>(i)) * plan[i];
    v.contraction = std::max(v.contraction, d);
  }
  return v;
}

}  // namespace holdfast::bench
