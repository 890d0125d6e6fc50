#include "common/sim/closed_loop.h"

#include <chrono>
#include <cmath>
#include <cstdlib>

#include "common/control/allocator.h"
#include "common/model/disturbance.h"

namespace holdfast::sim {

ThrusterFailure parseThrusterFailure(const std::string& text, int thrusters) {
  const size_t at = text.find('@');
  char* end = nullptr;
  const long i = at == std::string::npos ? -1 : std::strtol(text.c_str(), &end, 10);
  const bool index_ok = at != std::string::npos && end == text.c_str() + at && i >= 0 && i < thrusters;
  const double t = index_ok ? std::strtod(text.c_str() + at + 1, &end) : NAN;
  if (!index_ok || *end != '\0' || !std::isfinite(t) || t < 0) {
    throw config::ConfigError("command line --fail-thruster = '" + text + "': expected I@T with I in 0.." +
                              std::to_string(thrusters - 1) + " and T >= 0 s");
  }
  return {static_cast<int>(i), t};
}

RunSetup makeRunSetup(const config::Config& c) {
  RunSetup r;
  r.controller = config::controllerOptions(c);
  // The closed loop is lockstep: its deadline is the modelled one (docs/sil.md).
  r.controller.deadline_clock = config::lockstepDeadlineClock(c);
  const config::Actuators act = config::actuators(c);
  r.allocator.s = act.allocation;
  r.allocator.u_max = act.max_thrust_n;
  r.allocator.slew_rate_n_per_s = act.slew_rate_n_per_s;
  r.allocator.sample_period_s = c.control().sample_period_s();
  r.scenario = config::scenario(c, "");
  r.plant = config::plantVehicle(c, r.scenario);
  r.plant_options.sample_period_s = c.control().sample_period_s();
  r.plant_options.internal_step_s = c.plant().internal_step_s();
  r.tolerances.position_m = c.settling().position_tolerance_m();
  r.tolerances.angle_rad = c.settling().angle_tolerance_rad();
  r.thruster_names = act.names;
  r.u_max = act.max_thrust_n;
  return r;
}

RunResult runClosedLoop(const RunSetup& setup, const RunHooks& hooks) {
  using Clock = std::chrono::steady_clock;
  RunResult result;
  control::Controller controller(setup.controller);
  if (hooks.solve_hook) controller.setSolveHook(hooks.solve_hook);
  control::Allocator allocator(setup.allocator);
  const model::Plant plant(setup.plant, setup.allocator.s, setup.plant_options);
  const double dt = setup.plant_options.sample_period_s;
  model::DisturbanceGenerator disturbance(setup.scenario.disturbance, dt);
  const long long total = static_cast<long long>(std::llround(setup.scenario.duration_s / dt));
  result.steps.reserve(static_cast<size_t>(total));

  State x;
  x << setup.scenario.initial_eta, setup.scenario.initial_nu;
  ThrustVec applied = ThrustVec::Zero(setup.allocator.s.cols());
  bool have_applied = false;
  const bool optimizer = control::usesOptimizer(setup.controller.kind);
  const auto t0 = Clock::now();
  for (long long k = 0; k < total; ++k) {
    const double t = static_cast<double>(k) * dt;
    // The controller learns the allocator's health one period late, as over DDS.
    controller.setHealth(allocator.health());
    for (const auto& f : setup.failures) {
      if (k == static_cast<long long>(std::llround(f.time_s / dt))) allocator.failThruster(f.index);
    }
    const Vec6 tau_e = disturbance.next();

    control::ControlInput in;
    in.step = k;
    in.time_s = t;
    in.x = x;
    in.eta_d = setup.scenario.setpoint_eta;
    in.tau_e_inertial = tau_e;
    in.has_applied = have_applied;
    in.u_applied = applied;
    const auto received = Clock::now();
    const control::ControlOutput out = controller.step(in, received);
    const double step_ms = std::chrono::duration<double, std::milli>(Clock::now() - received).count();
    const control::ActuatorOutput act = allocator.apply(out.mode, out.thrust, out.wrench);

    StepRecord rec;
    rec.step = k;
    rec.t = t;
    rec.x = x;
    rec.eta_d = in.eta_d;
    rec.tau_e = tau_e;
    rec.mode = out.mode;
    rec.u_cmd = out.thrust;
    rec.u_applied = act.u;
    rec.wrench = out.wrench;
    rec.law = out.law;
    rec.status = out.status;
    rec.optimizer = optimizer;
    rec.solved = out.solved;
    rec.iterations = out.solve.iterations;
    rec.cost = out.solve.cost;
    rec.solve_ms = out.solve.solve_time_s * 1e3;
    rec.step_ms = step_ms;
    rec.contraction_margin = out.contraction_margin;
    rec.time_limit_hit = out.solve.time_limit_hit;
    rec.disturbance_estimate = out.disturbance_estimate;
    rec.healthy = allocator.health();
    result.steps.push_back(std::move(rec));

    State next;
    const model::PlantStatus ps = plant.step(x, act.u, tau_e, &next);
    if (ps != model::PlantStatus::kOk) {
      result.plant_failed = true;
      result.plant_error = std::string("plant step ") + std::to_string(k) + ": " + model::toString(ps);
      break;
    }
    x = next;
    applied = act.u;
    have_applied = true;
    if (hooks.progress && (k + 1) % hooks.progress_every == 0) hooks.progress(k + 1, total);
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  result.final_state = x;
  result.metrics = computeMetrics(result.steps, x, dt, setup.tolerances, wall);
  return result;
}

}  // namespace holdfast::sim
