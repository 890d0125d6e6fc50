// The controller's checks and its deadline watchdog.
#include "common/control/controller.h"

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <thread>

#include "common/config/setup.h"
#include "common/model/plant.h"
#include "tests/support/runs.h"

namespace holdfast::control {
namespace {

ControllerOptions options(const std::string& kind, double deadline_s = 0.0) {
  config::RunOverrides o;
  o.controller = kind;
  o.deadline_ms = deadline_s * 1e3;
  o.sensors = "ideal";    // the laws on the true state, thrust as commanded
  o.thrusters = "ideal";
  const config::LoadedConfig lc =
      config::loadForRun(holdfast::testing::sourcePath("deploy/config/sasuv6.pbtxt"), "", o);
  return config::controllerOptions(lc.merged);
}

State moving() {
  State x = State::Zero();
  x.head<6>() << 2.0, -1.0, 1.5, 0.1, -0.1, 0.7;
  x.tail<6>() << 0.3, -0.2, 0.25, 0.1, 0.05, -0.2;  // V != 0
  return x;
}

ControlInput input(long long step, const State& x) {
  ControlInput in;
  in.step = step;
  in.x = x;
  return in;
}

TEST(Contraction, ReducedFormEqualsTheConstraintAsWritten) {  // paper E9, E12
  const ControllerOptions o = options("lbmpc");
  SecondaryLaw law(o.model, o.law);
  law.setIntegral((Vec6() << 0.1, -0.2, 0.05, 0.01, 0.0, -0.02).finished());
  const State x = moving();
  const Vec6 eta_d = Vec6::Zero(), tau_e = (Vec6() << 0.3, -0.1, 0.2, 0, 0, 0).finished();
  ThrustVec u0(6), uw(6);
  u0 << 3, -2, 1, 4, -5, 2;
  uw << -1, 2, 0.5, 1, 2, -3;
  const double as_written = law.lyapunovRate(x, eta_d, o.s * uw + tau_e) - law.lyapunovRate(x, eta_d, o.s * u0 + tau_e);
  EXPECT_NEAR(as_written, Controller::contractionMargin(o.s, x, u0, uw), 1e-12);
  EXPECT_NE(as_written, 0.0);  // with V != 0 the constraint has content
}

TEST(Contraction, IsVacuousAtRest) {  // paper E12
  const ControllerOptions o = options("lbmpc");
  State x = moving();
  x.tail<6>().setZero();
  ThrustVec u0 = ThrustVec::Constant(6, 8.0), uw = ThrustVec::Constant(6, -8.0);
  EXPECT_EQ(Controller::contractionMargin(o.s, x, u0, uw), 0.0);
}

TEST(Contraction, PerAxisFormRefusesTradingPowerBetweenAxes) {  // paper E17
  // A move that adds surge power and removes as much yaw power passes the
  // printed scalar (18) exactly (margin 0) but fails the per-axis form.
  ControllerOptions o = options("lbmpc");
  State x = State::Zero();
  x(6) = 0.5;   // u, m/s
  x(11) = 0.5;  // r, rad/s
  const Vec6 w = (Vec6() << -2.0, 0, 0, 0, 0, 2.0).finished();  // S (u0 - u_omega)
  const ThrustVec uw = ThrustVec::Zero(6);
  const ThrustVec u0 = uw + o.s.fullPivLu().solve(w);
  ASSERT_NEAR((o.s * (u0 - uw) - w).norm(), 0.0, 1e-12);
  EXPECT_NEAR(Controller::contractionMargin(o.s, x, u0, uw), 0.0, 1e-12);
  o.mpc.contraction_tolerance_w = 0.0;
  o.mpc.contraction_form = ContractionForm::kScalar;
  EXPECT_TRUE(Controller::contractionHolds(o.mpc, o.s, x, u0, uw));
  o.mpc.contraction_form = ContractionForm::kPerAxis;
  EXPECT_FALSE(Controller::contractionHolds(o.mpc, o.s, x, u0, uw));  // yaw row: -1 W
  o.mpc.contraction_tolerance_w = 5.0;                               // 5/6 W per row: still short
  EXPECT_FALSE(Controller::contractionHolds(o.mpc, o.s, x, u0, uw));
  o.mpc.contraction_tolerance_w = 6.5;                               // 1.08 W per row
  EXPECT_TRUE(Controller::contractionHolds(o.mpc, o.s, x, u0, uw));
  // ...and the per-axis form never passes a move the scalar form (same
  // tolerance) refuses.
  const ThrustVec bad = uw + o.s.fullPivLu().solve((Vec6() << 20.0, 0, 0, 0, 0, 0).finished());
  o.mpc.contraction_form = ContractionForm::kScalar;
  EXPECT_FALSE(Controller::contractionHolds(o.mpc, o.s, x, bad, uw));
  o.mpc.contraction_form = ContractionForm::kPerAxis;
  EXPECT_FALSE(Controller::contractionHolds(o.mpc, o.s, x, bad, uw));
}

TEST(Contraction, AWeakPenaltyIsCaughtByTheExactCheck) {
  // With almost no penalty the solver ignores (18); without the restoration
  // of solve() the exact check must catch it and apply the secondary law.
  ControllerOptions o = options("lbmpc");
  o.mpc.contraction_penalty_weight = 1e-12;
  o.mpc.contraction_backoff_n = 0.0;
  o.mpc.restore_feasibility = false;
  Controller c(o);
  int violated = 0;
  State x = moving();
  for (int k = 0; k < 20; ++k) {
    const ControlOutput out = c.step(input(k, x), Clock::now());
    if (out.status == StepStatus::kContractionViolated) {
      ++violated;
      EXPECT_EQ(out.law, ActiveLaw::kSecondary);
      EXPECT_EQ(out.thrust, out.u_secondary);
    } else {
      EXPECT_TRUE(Controller::contractionHolds(o.mpc, o.s, x, out.thrust, out.u_secondary));
    }
    x.tail<6>() *= -1.0;  // turn the constraint round
  }
  EXPECT_GT(violated, 0);
}

TEST(Contraction, AWeakPenaltyIsRepairedBySolveAndTheMoveApplied) {
  // The same weak penalty with the restoration (the default): the solution's
  // first move is blended toward u_omega until (18) holds, so the optimiser's
  // move is applied, never refused, and it satisfies the exact check.
  ControllerOptions o = options("lbmpc");
  o.mpc.contraction_penalty_weight = 1e-12;
  o.mpc.contraction_backoff_n = 0.0;
  Controller c(o);
  State x = moving();
  int moved = 0;
  for (int k = 0; k < 20; ++k) {
    const ControlOutput out = c.step(input(k, x), Clock::now());
    EXPECT_EQ(out.status, StepStatus::kOk) << k << ": " << out.detail;
    EXPECT_EQ(out.law, ActiveLaw::kOptimizer) << k;
    EXPECT_TRUE(Controller::contractionHolds(o.mpc, o.s, x, out.thrust, out.u_secondary)) << k;
    if (out.solve.feasibility_shift_n > 1e-6) ++moved;
    x.tail<6>() *= -1.0;
  }
  EXPECT_GT(moved, 0) << "the weak penalty left no first move to repair: the test shows nothing";
}

TEST(Bounds, AWeakPenaltyIsCaughtByTheExactCheck) {
  ControllerOptions o = options("mpc");
  o.mpc.bound_penalty_weight = 1e-9;
  o.mpc.bound_backoff_n = 0.0;
  o.mpc.restore_feasibility = false;
  Controller c(o);
  State x = moving();
  x.head<3>() << 40, -40, 30;  // far away: the unconstrained optimum is far outside the box
  const ControlOutput out = c.step(input(0, x), Clock::now());
  EXPECT_EQ(out.status, StepStatus::kBoundViolated) << out.detail;
  EXPECT_EQ(out.law, ActiveLaw::kSecondary);
  EXPECT_LE(out.thrust.cwiseAbs().maxCoeff(), 8.0);
}

TEST(Bounds, AWeakPenaltyIsRepairedBySolveAndEveryMoveOfThePlanIsInTheBox) {
  ControllerOptions o = options("mpc");
  o.mpc.bound_penalty_weight = 1e-9;
  o.mpc.bound_backoff_n = 0.0;
  Mpc mpc(o.model, static_cast<int>(o.s.cols()), o.mpc);
  State x = moving();
  x.head<3>() << 40, -40, 30;
  MpcInput in;
  in.x0 = x;
  in.u_omega = ThrustVec::Zero(o.s.cols());
  in.lower = ThrustVec::Constant(o.s.cols(), -o.u_max);
  in.upper = ThrustVec::Constant(o.s.cols(), o.u_max);
  in.s = o.s;
  mpc.setWarmStart(in.u_omega);
  const MpcSummary sum = mpc.solve(in, nullptr);
  ASSERT_TRUE(sum.usable);
  EXPECT_GT(sum.feasibility_shift_n, 1.0) << "the unconstrained optimum is far outside the box";
  for (double u : mpc.plan()) EXPECT_LE(std::abs(u), o.u_max);
}

TEST(Bounds, TheDefaultPenaltyKeepsEveryMoveInsideTheBox) {
  for (const char* kind : {"mpc", "lbmpc"}) {
    Controller c(options(kind));
    State x = moving();
    x.head<3>() << 40, -40, 30;  // far away: every thruster wants more than 8 N
    for (int k = 0; k < 10; ++k) {
      const ControlOutput out = c.step(input(k, x), Clock::now());
      EXPECT_NE(out.status, StepStatus::kBoundViolated) << kind << ": " << out.detail;
      EXPECT_LE(out.thrust.cwiseAbs().maxCoeff(), 8.0) << kind;
      if (std::string(kind) == "mpc") {
        EXPECT_EQ(out.status, StepStatus::kOk) << out.detail;
      }
    }
  }
}

TEST(Watchdog, ASlowSolveFallsBackInThatPeriodEveryTimeAndIsNeverApplied) {
  Controller c(options("lbmpc", 0.010));
  // The injected delay is in the solver's path (the worker), not in the test.
  c.setSolveHook([](long long) { std::this_thread::sleep_for(std::chrono::milliseconds(30)); });
  State x = moving();
  for (int k = 0; k < 15; ++k) {
    const ControlOutput out = c.step(input(k, x), Clock::now());
    ASSERT_EQ(out.step, k);
    ASSERT_EQ(out.status, StepStatus::kDeadlineMissed) << "step " << k;
    ASSERT_EQ(out.law, ActiveLaw::kSecondary);
    ASSERT_EQ(out.thrust, out.u_secondary) << "a late solver result was applied at step " << k;
    ASSERT_FALSE(out.solved);
  }
}

TEST(Watchdog, OnlyTheSlowPeriodsFallBack) {
  Controller c(options("mpc", 0.010));  // no (18): every fallback here is the watchdog's
  c.setSolveHook([](long long step) {
    if (step % 3 == 1) std::this_thread::sleep_for(std::chrono::milliseconds(40));
  });
  State x = moving();
  for (int k = 0; k < 12; ++k) {
    // A new state arrives a sample later; the slow solve must not block it
    // beyond its own deadline, and the next fast solve must be used.
    const ControlOutput out = c.step(input(k, x), Clock::now());
    if (k % 3 == 1) {
      EXPECT_EQ(out.status, StepStatus::kDeadlineMissed) << k;
      EXPECT_EQ(out.thrust, out.u_secondary);
    } else if (k % 3 == 0 && k > 0) {
      // The worker may still be finishing the aborted solve: either it
      // finished in time (OK) or this step fell back too; never a late result.
      if (out.status == StepStatus::kOk) {
        EXPECT_TRUE(out.solved);
      } else {
        EXPECT_EQ(out.status, StepStatus::kDeadlineMissed);
        EXPECT_EQ(out.thrust, out.u_secondary);
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the sample period
  }
}

TEST(SolveTimeModel, GrowsWithTheDecisionVectorAsConfigured) {
  SolveTimeModel m;
  m.iteration_s = 1e-4;
  m.size_exponent = 3.0;
  EXPECT_DOUBLE_EQ(m.at(10, 5, 6), 10 * 1e-4);          // N n = 30: the reference
  EXPECT_DOUBLE_EQ(m.at(10, 10, 6), 10 * 1e-4 * 8.0);   // twice the size: 2^3
  EXPECT_DOUBLE_EQ(m.at(0, 20, 8), 0.0);
}

// Lockstep (paper-independent, issue #10): the deadline is checked against
// the modelled solve time, so a slow machine cannot change a command.
TEST(ModelledDeadline, LoadOnTheMachineChangesNothing) {
  ControllerOptions o = options("lbmpc", 0.010);
  o.deadline_clock = DeadlineClock::kModelled;
  Controller quiet(o), loaded(o);
  // The "loaded" solver takes 30 ms of wall clock per solve: three deadlines.
  loaded.setSolveHook([](long long) { std::this_thread::sleep_for(std::chrono::milliseconds(30)); });
  State x = moving();
  for (int k = 0; k < 5; ++k) {
    const ControlOutput a = quiet.step(input(k, x), Clock::now());
    const ControlOutput b = loaded.step(input(k, x), Clock::now() - std::chrono::seconds(1));
    ASSERT_EQ(a.status, b.status) << k;
    ASSERT_EQ(a.thrust, b.thrust) << k;
    EXPECT_NE(a.status, StepStatus::kDeadlineMissed) << k << ": " << a.detail;
    EXPECT_GT(a.modelled_solve_s, 0.0);
    EXPECT_LE(a.modelled_solve_s, o.deadline_s);
  }
}

TEST(ModelledDeadline, AModelledSolveOverTheDeadlineFallsBackEveryTimeAndIsNeverApplied) {
  ControllerOptions o = options("lbmpc", 0.010);
  o.deadline_clock = DeadlineClock::kModelled;
  o.solve_time_model.iteration_s = 1e-3;  // 20 iterations: 20 ms > 10 ms
  Controller c(o);
  State x = moving();
  for (int k = 0; k < 10; ++k) {
    const ControlOutput out = c.step(input(k, x), Clock::now());
    ASSERT_EQ(out.status, StepStatus::kDeadlineMissed) << k;
    ASSERT_EQ(out.law, ActiveLaw::kSecondary);
    ASSERT_EQ(out.thrust, out.u_secondary) << "a late solver result was applied at step " << k;
    ASSERT_GT(out.modelled_solve_s, o.deadline_s);
    ASSERT_NE(std::string(out.detail).find("modelled"), std::string::npos) << out.detail;
  }
}

TEST(ModelledDeadline, TheSameHistoryGivesTheSameWarmStartAsWaitingForever) {
  // A modelled deadline that is never missed changes nothing against
  // waiting for every solve (replay's mode): the same commands and warm starts.
  ControllerOptions modelled = options("lbmpc", 0.010), forever = options("lbmpc", 0.0);
  modelled.deadline_clock = DeadlineClock::kModelled;
  Controller a(modelled), b(forever);
  State x = moving();
  for (int k = 0; k < 5; ++k) {
    const ControlOutput oa = a.step(input(k, x), Clock::now());
    const ControlOutput ob = b.step(input(k, x), Clock::now());
    ASSERT_EQ(oa.thrust, ob.thrust) << k;
    ASSERT_EQ(a.lastWarmStart(), b.lastWarmStart()) << k;
  }
}

TEST(Watchdog, NonFiniteStateGivesZeroThrust) {
  Controller c(options("lbmpc"));
  State x = moving();
  x(7) = std::numeric_limits<double>::quiet_NaN();
  const ControlOutput out = c.step(input(0, x), Clock::now());
  EXPECT_EQ(out.status, StepStatus::kNonFiniteState);
  EXPECT_EQ(out.law, ActiveLaw::kHold);
  EXPECT_EQ(out.thrust.norm(), 0.0);
}

TEST(SecondaryLaw, PdHasNoIntegralAndPidClampsIt) {
  const ControllerOptions o = options("pid");
  SecondaryLawOptions lo = o.law;
  lo.integral = true;
  lo.integral_zone = Vec6::Constant(1e9);
  SecondaryLaw pid(o.model, lo);
  State x = State::Zero();
  x.head<3>() << 1.0, 1.0, 1.0;
  for (int k = 0; k < 100000; ++k) pid.integrate(x, Vec6::Zero(), 0.02, false);
  for (int i = 0; i < 6; ++i) {
    EXPECT_LE(std::abs(lo.gains.ki(i) * pid.integral()(i)), lo.integral_limit(i) + 1e-12);  // paper E5
  }
  EXPECT_GT(pid.integral()(0), 0.0);
  lo.integral = false;
  SecondaryLaw pd(o.model, lo);
  pd.integrate(x, Vec6::Zero(), 0.02, false);
  EXPECT_EQ(pd.integral().norm(), 0.0);
}

TEST(SecondaryLaw, SaturatedAxesDoNotWindUp) {
  const ControllerOptions o = options("pid");
  SecondaryLawOptions lo = o.law;
  lo.integral_zone = Vec6::Constant(1e9);
  SecondaryLaw pid(o.model, lo);
  State x = State::Zero();
  x(0) = 0.5;
  pid.integrate(x, Vec6::Zero(), 0.02, /*saturated=*/true);
  EXPECT_EQ(pid.integral()(0), 0.0);
  pid.integrate(x, Vec6::Zero(), 0.02, false);
  EXPECT_GT(pid.integral()(0), 0.0);
  x(0) = -0.5;  // unwinding is allowed while saturated
  const double before = pid.integral()(0);
  pid.integrate(x, Vec6::Zero(), 0.02, true);
  EXPECT_LT(pid.integral()(0), before);
}

TEST(Observer, EstimatesAConstantCurrent) {
  const ControllerOptions o = options("pid");
  model::VehicleParams p = o.model;
  const model::Plant plant(p, o.s, {0.02, 0.001});
  DisturbanceObserver obs(p, o.s, 2.0, 0.02);
  const Vec6 current = (Vec6() << 2.0, -1.0, 1.5, 0, 0, 0).finished();
  State x = State::Zero();
  x(5) = 0.8;  // heading north-east: the current is not along a body axis
  ThrustVec u = ThrustVec::Zero(6);
  for (int k = 0; k < 300; ++k) {
    State next;
    ASSERT_EQ(plant.step(x, u, current, &next), model::PlantStatus::kOk);
    obs.update(x, u, next);
    x = next;
  }
  // The estimate includes the restoring force the model also has, so compare
  // with what the model cannot explain: the current.
  EXPECT_LT((obs.estimateInertial() - current).norm(), 0.05 * current.norm()) << obs.estimateInertial().transpose();
}

// Replay starts part-way through a log from the recorded state: a controller
// restored from another's snapshot must then act exactly as that one does.
TEST(Snapshot, ARestoredControllerContinuesExactlyAsTheOriginal) {
  for (const char* kind : {"pid", "lbmpc"}) {
    const ControllerOptions o = options(kind);
    const model::Plant plant(o.model, o.s, {0.02, 0.001});
    Controller a(o);
    State x = moving();
    x.head<3>() << 3, -2, 1;
    const Vec6 current = (Vec6() << 0.5, -0.3, 0.2, 0, 0, 0).finished();
    ThrustVec u_prev = ThrustVec::Zero(6);
    std::unique_ptr<Controller> b;
    double worst = 0;
    for (int k = 0; k < 120; ++k) {
      ControlInput in = input(k, x);
      in.has_applied = k > 0;
      in.u_applied = u_prev;
      if (k == 60) {
        b = std::make_unique<Controller>(o);
        ASSERT_TRUE(b->restore(a.snapshot()));
      }
      const ControlOutput out = a.step(in, Clock::now());
      if (b) {
        const ControlOutput other = b->step(in, Clock::now());
        worst = std::max(worst, (other.thrust - out.thrust).cwiseAbs().maxCoeff());
        EXPECT_EQ(other.law, out.law) << kind << " step " << k;
        EXPECT_EQ(b->lastWarmStart(), a.lastWarmStart()) << kind << " step " << k;
      }
      State next;
      ASSERT_EQ(plant.step(x, out.thrust, current, &next), model::PlantStatus::kOk);
      x = next;
      u_prev = out.thrust;
    }
    EXPECT_EQ(worst, 0.0) << kind;
    // ...and one without the snapshot does not (the test can fail).
    Controller fresh(o);
    const ControlOutput f = fresh.step(input(200, x), Clock::now());
    const ControlOutput g = a.step(input(200, x), Clock::now());
    EXPECT_GT((f.thrust - g.thrust).cwiseAbs().maxCoeff(), 1e-6) << kind;
  }
  // A warm start of the wrong size is refused.
  Controller c(options("lbmpc"));
  Controller::Snapshot bad;
  bad.warm.assign(7, 0.0);
  EXPECT_FALSE(c.restore(bad));
}

}  // namespace
}  // namespace holdfast::control
