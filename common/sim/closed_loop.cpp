#include "common/sim/closed_loop.h"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <memory>

#include "common/config/loader.h"
#include "common/control/allocator.h"
#include "common/model/disturbance.h"
#include "common/sim/operator.h"

namespace holdfast::sim {

// config::kStepBytes (the work validation bounds) covers a step's record.
static_assert(sizeof(StepRecord) + 16 * sizeof(bool) <= config::kStepBytes / 2,
              "a step record outgrew config::kStepBytes: raise it (and docs/config.md)");

using config::Settling;

RunSetup makeRunSetup(const config::Config& c) {
  RunSetup r;
  r.controller = config::controllerOptions(c);
  // The closed loop is lockstep: its deadline is the modelled one (docs/sil.md).
  r.controller.deadline_clock = config::lockstepDeadlineClock(c);
  const config::Actuators act = config::actuators(c);
  r.allocator = config::allocatorOptions(c);
  r.esc = act.esc;
  r.realistic_sensors = config::realisticSensors(c);
  if (r.realistic_sensors) {
    r.sensors = config::sensorSuite(c);
    r.filter = config::filterOptions(c);
  }
  r.scenario = config::scenario(c, "");
  r.plant = config::plantVehicle(c, r.scenario);
  r.plant_options.sample_period_s = c.control().sample_period_s();
  r.plant_options.internal_step_s = c.plant().internal_step_s();
  // Settling with realistic sensors uses its own, wider tolerance: the
  // vehicle cannot hold closer than its navigation knows where it is.
  const Settling& st = c.settling();
  const bool wide = r.realistic_sensors && st.has_realistic_position_tolerance_m();
  r.tolerances.position_m = wide ? st.realistic_position_tolerance_m() : st.position_tolerance_m();
  r.tolerances.angle_rad = wide && st.has_realistic_angle_tolerance_rad() ? st.realistic_angle_tolerance_rad() : st.angle_tolerance_rad();
  r.thruster_names = act.names;
  r.u_max = act.max_thrust_n;
  r.vehicle_ops = config::vehicleOps(c);
  return r;
}

HoldWindow RunSetup::holdWindow() const {
  HoldWindow w;
  w.realistic_sensors = realistic_sensors;
  for (const Injection& in : injections) {
    if (!w.have_fault || in.start_s < w.fault_start_s) {
      w.have_fault = true;
      w.fault_start_s = in.start_s;
      w.fault_end_s = in.end_s();
    }
  }
  return w;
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
  // Issue #11: the simulated sensors sample the truth at every internal
  // step; the filter turns what reached the vehicle into the controller's state.
  std::unique_ptr<nav::SensorSimulator> sensors;
  std::unique_ptr<nav::Navigator> navigator;
  if (setup.realistic_sensors) {
    sensors = std::make_unique<nav::SensorSimulator>(setup.sensors, setup.plant_options.internal_step_s);
    navigator = std::make_unique<nav::Navigator>(setup.filter);
  }
  model::ThrusterBank bank(setup.esc);

  State x;
  x << setup.scenario.initial_eta, setup.scenario.initial_nu;
  ThrustVec applied = ThrustVec::Zero(setup.allocator.s.cols());
  bool have_applied = false;
  const bool optimizer = control::usesOptimizer(setup.controller.kind);
  ops::VehicleOps vops(setup.vehicle_ops, setup.scenario.setpoint_eta, dt);
  LockstepOperator op(setup.injections, dt);
  const auto t0 = Clock::now();
  for (long long k = 0; k < total; ++k) {
    const double t = static_cast<double>(k) * dt;
    // The controller learns the allocator's health one period late, as over DDS.
    controller.setHealth(allocator.health());
    applyThrusterInjections(setup.injections, k, dt, &allocator);
    const Vec6 tau_e = disturbance.next();

    StepRecord rec;
    rec.est = x;
    ops::OpsInput oi;
    oi.t_s = t;
    oi.eta = x.head<6>();
    oi.nav_valid = oi.nav_healthy = true;
    if (navigator) {
      const nav::NavEstimate est = navigator->step(t, sensors->deliver(t));
      rec.est << est.eta, est.nu;
      rec.nav_valid = est.initialised;
      rec.nav_health = static_cast<int>(est.health);
      rec.nav_cov = navCov4(est.covariance);
      for (long long r : est.rejected) rec.nav_rejected += r;
      oi = opsInputFromNav(t, est.eta, est.initialised, rec.nav_health, est.age_s, setup.filter.stale_after_s);
    }
    oi.allocation_ok = allocationSpans(setup.allocator.s, allocator.health());
    const HealthSample hs = simulatedHealth(setup.injections, t);
    oi.have_health = true;
    oi.leak = hs.leak;
    oi.battery_v = hs.battery_v;
    op.apply(k, oi, &vops, &result.events);
    const ops::OpsOutput oo = vops.step(oi);
    for (auto& e : vops.takeEvents()) result.events.push_back(std::move(e));

    control::ControlInput in;
    in.step = k;
    in.time_s = t;
    in.x = rec.est;
    in.state_valid = rec.nav_valid;
    in.eta_d = oo.eta_ref;
    in.thrust_allowed = oo.thrust_allowed;
    if (setup.vehicle_ops.reference.enabled && optimizer && oo.thrust_allowed) {
      vops.preview(setup.controller.mpc.horizon + 1, &in.eta_preview);
    }
    in.tau_e_inertial = tau_e;
    in.has_applied = have_applied;
    in.u_applied = applied;
    const auto received = Clock::now();
    const control::ControlOutput out = controller.step(in, received);
    const double step_ms = std::chrono::duration<double, std::milli>(Clock::now() - received).count();
    // The allocator enforces the mode again: no thrust unless it allows it.
    const control::ActuatorOutput act =
        oo.thrust_allowed ? allocator.apply(out.mode, out.thrust, out.wrench) : allocator.neutral();

    rec.step = k;
    rec.t = t;
    rec.x = x;
    rec.eta_d = in.eta_d;
    rec.tau_e = tau_e;
    rec.mode = out.mode;
    rec.u_cmd = out.thrust;
    rec.u_applied = act.u;
    rec.esc_us = act.esc_us;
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
    rec.vehicle_mode = static_cast<int>(oo.mode);
    rec.failsafe_action = static_cast<int>(oo.action);
    rec.thrust_allowed = oo.thrust_allowed;
    rec.target = oo.target;
    result.vehicle_mode_final = oo.label;
    result.steps.push_back(std::move(rec));

    State next;
    if (sensors) applySensorInjections(setup.injections, t, sensors.get());
    const long long n0 = k * plant.substeps();
    const model::SubstepObserver observe = [&](int i, const State& xs, const State& xd) {
      sensors->observe(n0 + i, xs, xd);
    };
    const model::PlantStatus ps = setup.esc.empty()
                                      ? plant.step(x, act.u, tau_e, &next, sensors ? observe : model::SubstepObserver{})
                                      : plant.stepEsc(x, &bank, act.esc_us, tau_e, &next, sensors ? observe : model::SubstepObserver{});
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
  addNavigationMetrics(&result.metrics, result.steps, dt, setup.holdWindow());
  result.metrics.events = result.events;
  result.metrics.vehicle_mode_final = result.vehicle_mode_final;
  return result;
}

Eigen::Matrix4d navCov4(const nav::Cov12& c) {
  const int idx[4] = {0, 1, 2, 5};
  Eigen::Matrix4d p;
  for (int a = 0; a < 4; ++a) {
    for (int b = 0; b < 4; ++b) p(a, b) = c(idx[a], idx[b]);
  }
  return p;
}

bool applyThrusterInjections(const std::vector<Injection>& injections, long long k, double dt, control::Allocator* allocator) {
  bool changed = false;
  for (const Injection& in : injections) {
    if (!in.thruster) continue;
    const size_t i = static_cast<size_t>(in.thruster_index);
    // From the step of its start (as --fail-thruster always did) to the step of its end.
    const bool failed = k >= std::llround(in.start_s / dt) && (in.permanent() || k < std::llround(in.end_s() / dt));
    if (failed && allocator->health()[i]) {
      allocator->failThruster(in.thruster_index);
      changed = true;
    } else if (!failed && !allocator->health()[i] && !in.permanent() && k == std::llround(in.end_s() / dt)) {
      std::vector<bool> h = allocator->health();
      h[i] = true;
      allocator->setHealth(h);
      changed = true;
    }
  }
  return changed;
}

void applySensorInjections(const std::vector<Injection>& injections, double t, nav::SensorSimulator* sensors) {
  bool out[nav::kSensorKinds] = {false, false, false, false, false};
  bool outliers = false;
  for (const Injection& in : injections) {
    if (!in.sensorFault() || !in.activeAt(t)) continue;
    if (in.ops == OpsFault::kNav) {
      out[static_cast<int>(nav::SensorKind::kDvl)] = out[static_cast<int>(nav::SensorKind::kFix)] = true;
    } else if (in.fix_outliers) {
      outliers = true;
    } else {
      out[static_cast<int>(in.sensor)] = true;
    }
  }
  for (int i = 0; i < nav::kSensorKinds; ++i) sensors->setOutage(static_cast<nav::SensorKind>(i), out[i]);
  sensors->setFixOutliers(outliers);
}

}  // namespace holdfast::sim
