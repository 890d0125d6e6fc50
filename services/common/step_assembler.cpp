#include "services/common/step_assembler.h"

#include <cmath>

#include "common/sim/closed_loop.h"

namespace holdfast::service {

void StepAssembler::add(const msg::VehicleState& m) {
  newest_ = std::max(newest_, static_cast<long long>(m.step()));
  states_[m.step()] = m;
}

void StepAssembler::add(msg::VehicleState&& m) {
  newest_ = std::max(newest_, static_cast<long long>(m.step()));
  put(&states_, std::move(m));
}

model::State StepAssembler::newestState() const {
  return states_.empty() ? model::State::Zero() : stateOf(states_.rbegin()->second);
}

std::vector<sim::StepRecord> StepAssembler::records(long long total, const model::Vec6& default_setpoint, bool optimizer,
                                               model::State* final_state, bool* have_final) const {
  std::vector<sim::StepRecord> out;
  model::Vec6 eta_d = default_setpoint;
  std::vector<bool> healthy(static_cast<size_t>(n_), true);
  model::ThrustVec held = model::ThrustVec::Zero(n_);  // real time: the plant holds the last command
  if (total < 0) total = newest_;
  // Only the steps the states hold (issue #16: a log with one state at step
  // 2^31 made this walk every step up to it).
  for (auto s = states_.lower_bound(0); s != states_.end() && s->first < total; ++s) {
    const long long k = s->first;
    sim::StepRecord r;
    r.step = k;
    r.t = s->second.sim_time_s();
    r.x = stateOf(s->second);
    r.optimizer = optimizer;
    r.u_cmd = model::ThrustVec::Zero(n_);
    r.u_applied = model::ThrustVec::Zero(n_);
    if (const auto d = disturbances_.find(k); d != disturbances_.end()) r.tau_e = vec6(d->second.tau_e());
    if (const auto st = statuses_.find(k); st != statuses_.end()) {
      eta_d = vec6(st->second.eta_d());
      r.iterations = st->second.iterations();
      r.cost = st->second.cost();
      r.contraction_margin = st->second.contraction_margin();
      r.disturbance_estimate = vec6(st->second.disturbance_estimate());
      r.target = vec6(st->second.target());
    }
    r.eta_d = eta_d;
    if (const auto c = commands_.find(k); c != commands_.end()) {
      r.mode = c->second.mode() == 1 ? control::CommandMode::kWrench : control::CommandMode::kThrust;
      r.u_cmd = thrustOf(c->second.thrust(), n_);
      r.law = static_cast<control::ActiveLaw>(c->second.law());
      r.status = static_cast<control::StepStatus>(c->second.status());
      r.solve_ms = c->second.solve_time_ms();
      r.step_ms = r.solve_ms;
      r.vehicle_mode = c->second.vehicle_mode();
      r.failsafe_action = c->second.failsafe_action();
      r.thrust_allowed = c->second.thrust_allowed();
      r.solved = r.law == control::ActiveLaw::kOptimizer;
      // No margin where no law ran (zero thrust), as the in-process run records it.
      if (r.law == control::ActiveLaw::kHold) r.contraction_margin = std::nan("");
    } else {
      r.law = control::ActiveLaw::kHold;  // no command for this step (the controller was gone)
      r.optimizer = false;
    }
    if (const auto a = actuators_.find(k); a != actuators_.end()) {
      held = thrustOf(a->second.thrust(), n_);
      if (a->second.thrust_model() == 1) r.esc_us = thrustOf(a->second.esc_us(), n_);
    }
    r.u_applied = held;
    // What the controller was given (issue #11); a log without the topic:
    // the truth, as the controller had it then.
    r.est = r.x;
    if (const auto nv = navigation_.find(k); nv != navigation_.end()) {
      r.est = stateOf(nv->second);
      r.nav_valid = nv->second.initialised();
      r.nav_health = nv->second.health();
      r.nav_cov = sim::navCov4(covarianceOf(nv->second));
      for (long long rej : nv->second.rejected()) r.nav_rejected += rej;
    }
    if (const auto h = healths_.find(k); h != healths_.end()) {
      for (int i = 0; i < n_; ++i) healthy[static_cast<size_t>(i)] = h->second.healthy()[static_cast<size_t>(i)];
    }
    r.healthy = healthy;
    out.push_back(std::move(r));
  }
  const auto f = states_.find(total);
  *have_final = f != states_.end();
  *final_state = *have_final ? stateOf(f->second) : (out.empty() ? model::State::Zero() : out.back().x);
  return out;
}

}  // namespace holdfast::service
