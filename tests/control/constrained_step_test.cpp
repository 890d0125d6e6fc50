// The constrained Riccati step (solver "riccati_qp", issue #14): the first
// move's small dense QP against an enumeration of every active set; plans
// that are feasible as the solver leaves them, with no restoring; and the
// closed loop against the penalty step's.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/config/loader.h"
#include "common/control/small_qp.h"
#include "tests/support/runs.h"

namespace holdfast {
namespace {

using control::SmallQp;
using control::ThrustVec;

// Every subset of at most n constraints held as equalities: the feasible
// KKT point with non-negative multipliers of the lowest cost (the convex
// QP's optimum).
double enumerate(const SmallQp& qp, SmallQp::Vec* best) {
  const int n = static_cast<int>(qp.g.size()), m = 2 * n + qp.rows;
  std::vector<Eigen::VectorXd> a(static_cast<size_t>(m));
  std::vector<double> b(static_cast<size_t>(m));
  for (int j = 0; j < m; ++j) {
    Eigen::VectorXd row = Eigen::VectorXd::Zero(n);
    if (j < n) {
      row(j) = 1.0;
      b[static_cast<size_t>(j)] = qp.hi(j);
    } else if (j < 2 * n) {
      row(j - n) = -1.0;
      b[static_cast<size_t>(j)] = -qp.lo(j - n);
    } else {
      row = qp.c[j - 2 * n];
      b[static_cast<size_t>(j)] = qp.e[j - 2 * n];
    }
    a[static_cast<size_t>(j)] = row;
  }
  double best_cost = std::numeric_limits<double>::infinity();
  for (int mask = 0; mask < (1 << m); ++mask) {
    std::vector<int> set;
    for (int j = 0; j < m; ++j) {
      if (mask & (1 << j)) set.push_back(j);
    }
    if (static_cast<int>(set.size()) > n) continue;
    const int k = static_cast<int>(set.size());
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(n + k, n + k);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(n + k);
    kkt.topLeftCorner(n, n) = qp.h;
    rhs.head(n) = -qp.g;
    for (int w = 0; w < k; ++w) {
      kkt.block(0, n + w, n, 1) = a[static_cast<size_t>(set[static_cast<size_t>(w)])];
      kkt.block(n + w, 0, 1, n) = a[static_cast<size_t>(set[static_cast<size_t>(w)])].transpose();
      rhs(n + w) = b[static_cast<size_t>(set[static_cast<size_t>(w)])];
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(kkt);
    if (lu.rank() < n + k) continue;
    const Eigen::VectorXd sol = lu.solve(rhs);
    const Eigen::VectorXd x = sol.head(n);
    bool ok = (sol.tail(k).array() >= -1e-9).all();
    for (int j = 0; j < m && ok; ++j) ok = a[static_cast<size_t>(j)].dot(x) <= b[static_cast<size_t>(j)] + 1e-9;
    if (!ok) continue;
    const double cost = 0.5 * x.dot(qp.h * x) + qp.g.dot(x);
    if (cost < best_cost) {
      best_cost = cost;
      *best = x;
    }
  }
  return best_cost;
}

TEST(SmallQp, FindsTheOptimumThatEnumeratingEveryActiveSetFinds) {
  std::mt19937 rng(20261221);
  std::normal_distribution<double> gauss(0.0, 1.0);
  int constrained = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = trial % 2 == 0 ? 4 : 6;  // 6: the fixed-size path (six thrusters); 4: the dynamic one
    SmallQp qp;
    Eigen::MatrixXd l = Eigen::MatrixXd::NullaryExpr(n, n, [&] { return gauss(rng); });
    qp.h = l * l.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
    qp.g = SmallQp::Vec::NullaryExpr(n, [&] { return 3.0 * gauss(rng); });
    qp.lo = SmallQp::Vec::NullaryExpr(n, [&] { return -std::abs(gauss(rng)); });
    qp.hi = SmallQp::Vec::NullaryExpr(n, [&] { return std::abs(gauss(rng)); });
    qp.rows = 2;
    for (int r = 0; r < qp.rows; ++r) {
      qp.c[r] = SmallQp::Vec::NullaryExpr(n, [&] { return gauss(rng); });
      qp.e[r] = std::abs(gauss(rng)) * 0.3;  // x = 0 is feasible
    }
    SmallQp::Vec x = SmallQp::Vec::Zero(n), best(n);
    const control::SmallQpResult res = control::solveSmallQp(qp, &x);
    ASSERT_TRUE(res.ok) << trial;
    ASSERT_TRUE(res.optimal) << trial << ": " << res.iterations << " iterations";
    const double want = enumerate(qp, &best);
    const double got = 0.5 * x.dot(qp.h * x) + qp.g.dot(x);
    EXPECT_NEAR(got, want, 1e-9 * (1.0 + std::abs(want))) << trial;
    EXPECT_LT((x - best).lpNorm<Eigen::Infinity>(), 1e-6) << trial;
    const Eigen::VectorXd free = -qp.h.llt().solve(Eigen::VectorXd(qp.g));
    if ((free - Eigen::VectorXd(x)).norm() > 1e-6) ++constrained;
  }
  EXPECT_GT(constrained, 100) << "most cases must have constraints that bind";
}

TEST(SmallQp, RefusesAStartOutsideTheConstraints) {
  SmallQp qp;
  qp.h = SmallQp::Mat::Identity(2, 2);
  qp.g = SmallQp::Vec::Zero(2);
  qp.lo = SmallQp::Vec::Constant(2, -1.0);
  qp.hi = SmallQp::Vec::Constant(2, 1.0);
  SmallQp::Vec x = SmallQp::Vec::Constant(2, 2.0);
  EXPECT_FALSE(control::solveSmallQp(qp, &x).ok);
}

// The plan as the constrained step leaves it, with solve()'s restoring off:
// every move inside the backed-off box and the first on the right side of
// every row of (18). The penalty step on the same problems is the control:
// it must leave some plan outside, or the case does not test anything.
TEST(ConstrainedStep, LeavesEveryPlanFeasibleWithoutRestoring) {
  config::RunOverrides o = testing::overrides("lbmpc", "1,1,1,0,0,0", 1.0);
  const config::LoadedConfig lc = config::loadForRun(testing::sourcePath("deploy/config/sasuv6.pbtxt"), "", o);
  const control::ControllerOptions co = config::controllerOptions(lc.merged);
  double worst[2] = {0.0, 0.0};
  for (const int horizon : {5, 20}) {
    for (int b = 0; b < 2; ++b) {
      control::MpcOptions mo = co.mpc;
      mo.horizon = horizon;
      mo.restore_feasibility = false;
      mo.backend = b == 0 ? control::SolverBackend::kRiccati : control::SolverBackend::kRiccatiQp;
      testing::TransientProblem p = testing::transientProblem(co, horizon);
      control::Mpc mpc(co.model, 6, mo);
      for (int step = 0; step < 40; ++step) {
        // Along a made-up transient: the state turns and the box narrows on one thruster.
        control::MpcInput in = p.in;
        in.x0.tail<6>() *= std::cos(0.3 * step);
        in.x0(5) += 0.05 * step;
        in.upper(step % 6) = 3.0;
        in.u_omega = in.u_omega.cwiseMin(in.upper);  // the secondary law's thrust is allocated in the box
        if (step == 0) mpc.setPlan(p.warm);
        const control::MpcSummary s = mpc.solve(in, nullptr);
        ASSERT_TRUE(s.usable) << horizon << "/" << b << "/" << step << ": " << s.termination;
        const double back = mo.bound_backoff_n;
        for (size_t k = 0; k < mpc.plan().size(); ++k) {
          const int i = static_cast<int>(k % 6);
          const double u = mpc.plan()[k];
          const double v = std::max(u - (in.upper(i) - back), (in.lower(i) + back) - u);
          worst[b] = std::max(worst[b], v);
        }
        const ThrustVec u0 = mpc.firstMove();
        for (const control::Mpc::HalfSpace& h : mpc.contractionHalfSpaces(in)) {
          worst[b] = std::max(worst[b], h.normal.dot(u0) - h.offset);
        }
        mpc.shiftWarmStart();
      }
    }
  }
  std::printf("worst violation: penalty step %.3g N, constrained step %.3g N\n", worst[0], worst[1]);
  EXPECT_GT(worst[0], 1e-6) << "the penalty step must leave something outside here";
  EXPECT_LT(worst[1], 1e-9);
}

// The warm working set (each step's first active set also holds the moves
// the last step ended holding at a bound): along the controller's own
// transient (a closed loop's recorded states, each solve warm-started from
// the last one's shifted plan, as the controller does) it must take fewer
// iterations than the gradient's set alone and end no higher in cost.
TEST(ConstrainedStep, TheWarmWorkingSetTakesFewerIterations) {
  for (const int horizon : {5, 20}) {
    const testing::ReplayedStates r = testing::replayedStates(horizon, 6.0);
    long iterations[2] = {0, 0};
    double cost[2] = {0.0, 0.0};
    for (int w = 0; w < 2; ++w) {
      control::MpcOptions mo = r.options.mpc;
      mo.backend = control::SolverBackend::kRiccatiQp;
      mo.qp_warm_working_set = w == 1;
      control::Mpc mpc(r.options.model, 6, mo);
      bool first = true;
      for (const control::MpcInput& in : r.inputs) {
        if (first) mpc.setWarmStart(in.u_omega);
        else mpc.shiftWarmStart();
        first = false;
        const control::MpcSummary s = mpc.solve(in, nullptr);
        ASSERT_TRUE(s.usable) << s.termination;
        iterations[w] += s.iterations;
        cost[w] += s.cost;
      }
    }
    std::printf("N = %d, %zu solves: iterations %ld (gradient's set) / %ld (warm), mean cost %.6f / %.6f\n", horizon,
                r.inputs.size(), iterations[0], iterations[1], cost[0] / static_cast<double>(r.inputs.size()),
                cost[1] / static_cast<double>(r.inputs.size()));
    EXPECT_LT(iterations[1], iterations[0]);
    EXPECT_LE(cost[1], cost[0] * (1.0 + 1e-6));
  }
}

// The closed loop a user sees (20 s, ideal and realistic) against the
// penalty step's, the solver shipped before it: the IAE to 1 %, the
// settling to a quarter of a second. It is a different solution (a lower
// cost at every horizon, bench/results.md), not the same iterates: measured
// here 4.84 against 4.92 s (ideal) and 6.30 against 6.10 s (realistic).
// The penalty step runs as it was shipped, to function_tolerance 1e-10;
// the constrained step as it is, to realistic_function_tolerance on
// realistic sensors (issue #14: 6.30 s at either tolerance, while the
// penalty step's settling moves to 5.98 s at 1e-7, and its 60 s moderate
// run's from 55.76 to 59.68 s: docs/controllers.md "The default job's
// tolerance").
TEST(ConstrainedStep, TheClosedLoopIsThePenaltyStepsToOnePercentOfIae) {
  for (const bool ideal : {true, false}) {
    const testing::LoopFigures a = testing::closedLoopWithSolver("riccati", ideal, 20.0, false);
    const testing::LoopFigures b = testing::closedLoopWithSolver("riccati_qp", ideal);
    std::printf("%s: settle %.2f / %.2f s, IAE %.9g / %.9g (riccati / riccati_qp)\n", ideal ? "ideal" : "realistic",
                a.settle_s, b.settle_s, a.iae, b.iae);
    EXPECT_NEAR(b.settle_s, a.settle_s, 0.25);
    EXPECT_NEAR(b.iae, a.iae, 0.01 * a.iae);
  }
}

}  // namespace
}  // namespace holdfast
