// Closed-loop runs from the shipped profiles, for tests.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/config/overrides.h"
#include "common/config/setup.h"
#include "common/control/secondary_law.h"
#include "common/model/allocation.h"
#include "common/sim/closed_loop.h"
#include "tests/support/process.h"

namespace holdfast::testing {

inline sim::RunSetup setupFor(const config::RunOverrides& o, const std::string& profile = "sasuv6") {
  const config::LoadedConfig lc =
      config::loadForRun(sourcePath("deploy/config/" + profile + ".pbtxt"), "", o);
  return sim::makeRunSetup(lc.merged);
}

inline config::RunOverrides overrides(const std::string& controller, const std::string& initial, double duration,
                                      double deadline_ms = 0.0) {
  config::RunOverrides o;
  o.controller = controller;
  o.initial = initial;
  o.duration_s = duration;
  o.deadline_ms = deadline_ms;  // 0: wait for the solver, so results do not depend on timing
  // The control laws' own tests: the true state and thrust as commanded
  // (navigation and thrusters have theirs: tests/nav, tests/sim).
  o.sensors = "ideal";
  o.thrusters = "ideal";
  return o;
}

// The default job's closed loop for `duration` s (or on ideal sensors and
// thrusters) with control.mpc.solver set: its settling time and IAE.
// Without `realistic_tolerance` the solver stops at the profile's
// function_tolerance on realistic sensors too, as before issue #14's
// realistic_function_tolerance.
struct LoopFigures {
  double settle_s = 0.0;
  double iae = 0.0;
};
inline LoopFigures closedLoopWithSolver(const std::string& solver, bool ideal, double duration = 20.0,
                                        bool realistic_tolerance = true) {
  config::RunOverrides o;
  o.duration_s = duration;
  o.deadline_ms = 0.0;
  if (ideal) {
    o.sensors = "ideal";
    o.thrusters = "ideal";
  }
  config::LoadedConfig lc = config::loadForRun(sourcePath("deploy/config/sasuv6.pbtxt"), "", o);
  lc.merged.mutable_control()->mutable_mpc()->set_solver(solver);
  lc.merged.mutable_control()->mutable_mpc()->clear_realistic_solver();  // `solver` on either sensors
  if (!realistic_tolerance) lc.merged.mutable_control()->mutable_mpc()->clear_realistic_function_tolerance();
  const sim::RunResult r = sim::runClosedLoop(sim::makeRunSetup(lc.merged));
  LoopFigures f;
  if (r.plant_failed) throw std::runtime_error("plant failed: " + r.plant_error);
  if (!r.metrics.settle_time_s.has_value()) throw std::runtime_error(solver + ": did not settle");
  f.settle_s = *r.metrics.settle_time_s;
  f.iae = r.metrics.iae;
  return f;
}

// The MPC's inputs along a recorded closed loop: each step's state and
// setpoint, the secondary law's thrust (18) with its integral carried along
// the states (as the controller's law would), in the symmetric box
// [-u_max, u_max] on every thruster, no disturbance estimate.
inline std::vector<control::MpcInput> mpcInputsAlong(const std::vector<sim::StepRecord>& steps,
                                                     const control::ControllerOptions& o, bool integral) {
  control::SecondaryLawOptions law = o.law;
  law.integral = integral;
  control::SecondaryLaw sl(o.model, law);
  const model::ThrustVec lo = model::ThrustVec::Constant(o.s.cols(), -o.u_max);
  const model::ThrustVec hi = model::ThrustVec::Constant(o.s.cols(), o.u_max);
  std::vector<control::MpcInput> out;
  out.reserve(steps.size());
  for (const auto& s : steps) {
    control::MpcInput in;
    in.x0 = s.x;
    in.eta_d = s.eta_d;
    in.tau_e_body = model::Vec6::Zero();
    in.u_omega = model::allocateBounded(o.s, sl.wrench(s.x, s.eta_d, model::Vec6::Zero()), lo, hi).u;
    in.lower = lo;
    in.upper = hi;
    in.s = o.s;
    out.push_back(in);
    sl.integrate(s.x, s.eta_d, o.sample_period_s, false);
  }
  return out;
}

// The LBMPC's own closed loop (nominal, ideal sensors and thrusters, no
// deadline) at this horizon for `duration` s, as the solver's inputs.
struct ReplayedStates {
  control::ControllerOptions options;
  std::vector<control::MpcInput> inputs;
};
inline ReplayedStates replayedStates(int horizon, double duration) {
  config::RunOverrides o = overrides("lbmpc", "", duration);
  o.initial.reset();  // the scenario's start
  o.horizon = horizon;
  const config::LoadedConfig lc = config::loadForRun(sourcePath("deploy/config/sasuv6.pbtxt"), "", o);
  ReplayedStates r;
  r.options = config::controllerOptions(lc.merged);
  r.inputs = mpcInputsAlong(sim::runClosedLoop(sim::makeRunSetup(lc.merged)).steps, r.options, true);
  return r;
}

// One receding-horizon problem of the shipped vehicle in a transient: a
// state away from the setpoint and moving, a disturbance, the secondary
// law's thrust; and a warm start of N x 6 moves, some at the bounds.
struct TransientProblem {
  control::MpcInput in;
  std::vector<double> warm;
};
inline TransientProblem transientProblem(const control::ControllerOptions& co, int horizon) {
  TransientProblem p;
  model::State x = model::State::Zero();
  x.head<6>() << 1.0, -0.5, 0.8, 0.1, -0.05, 0.6;
  x.tail<6>() << 0.2, 0.1, -0.1, 0.05, 0.02, -0.1;
  p.in.x0 = x;
  p.in.s = co.s;
  p.in.lower = model::ThrustVec::Constant(6, -8.0);
  p.in.upper = model::ThrustVec::Constant(6, 8.0);
  p.in.tau_e_body << 0.5, -0.2, 0.3, 0, 0, 0.01;
  control::SecondaryLaw law(co.model, co.law);
  p.in.u_omega = model::allocateBounded(co.s, law.wrench(x, model::Vec6::Zero(), model::Vec6::Zero()), p.in.lower,
                                        p.in.upper).u;
  p.warm.resize(static_cast<size_t>(horizon * 6));
  for (size_t i = 0; i < p.warm.size(); ++i) p.warm[i] = 7.5 * std::sin(1.0 + static_cast<double>(i));
  return p;
}

}  // namespace holdfast::testing
