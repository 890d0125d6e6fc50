#include "services/cli/recorder.h"

namespace holdfast::cli {

using transport::Ordering;

Recorder::Recorder(transport::Participant& p, bool realtime, int thrusters) : n_(thrusters) {
  const std::string qos = realtime ? "realtime" : "logger";
  namespace t = transport::topic;
  const size_t q = 1 << 16;
  state_ = p.reader<msg::VehicleState>(t::kVehicleState, qos, &notifier_, Ordering::kAny, q);
  disturbance_ = p.reader<msg::Disturbance>(t::kDisturbance, qos, &notifier_, Ordering::kAny, q);
  command_ = p.reader<msg::ThrustCommand>(t::kThrustCommand, qos, &notifier_, Ordering::kAny, q);
  actuator_ = p.reader<msg::ActuatorCommand>(t::kActuatorCommand, qos, &notifier_, Ordering::kAny, q);
  status_ = p.reader<msg::ControllerStatus>(t::kControllerStatus, "logger", &notifier_, Ordering::kAny, q);
  health_ = p.reader<msg::AllocatorStatus>(t::kAllocatorStatus, "logger", &notifier_, Ordering::kAny, q);
}

bool Recorder::matched() const {
  return state_->matchedWriters() > 0 && disturbance_->matchedWriters() > 0 && command_->matchedWriters() > 0 &&
         actuator_->matchedWriters() > 0 && status_->matchedWriters() > 0 && health_->matchedWriters() > 0;
}

long long Recorder::drain() {
  msg::VehicleState s;
  while (state_->take(&s)) {
    newest_ = std::max(newest_, static_cast<long long>(s.step()));
    states_[s.step()] = s;
  }
  msg::Disturbance d;
  while (disturbance_->take(&d)) disturbances_[d.step()] = d;
  msg::ThrustCommand c;
  while (command_->take(&c)) commands_[c.step()] = c;
  msg::ActuatorCommand a;
  while (actuator_->take(&a)) actuators_[a.step()] = a;
  msg::ControllerStatus st;
  while (status_->take(&st)) statuses_[st.step()] = st;
  msg::AllocatorStatus h;
  while (health_->take(&h)) healths_[h.step()] = h;
  return newest_;
}

model::State Recorder::newestState() const {
  return states_.empty() ? model::State::Zero() : service::stateOf(states_.rbegin()->second);
}

long long Recorder::dropped() const {
  return state_->counters().dropped() + disturbance_->counters().dropped() + command_->counters().dropped() +
         actuator_->counters().dropped() + status_->counters().dropped() + health_->counters().dropped();
}

std::vector<sim::StepRecord> Recorder::records(long long total, const model::Vec6& default_setpoint, bool optimizer,
                                               model::State* final_state, bool* have_final) const {
  std::vector<sim::StepRecord> out;
  model::Vec6 eta_d = default_setpoint;
  std::vector<bool> healthy(static_cast<size_t>(n_), true);
  model::ThrustVec held = model::ThrustVec::Zero(n_);  // real time: the plant holds the last command
  for (long long k = 0; k < total; ++k) {
    const auto s = states_.find(k);
    if (s == states_.end()) continue;  // not published (the run ended early)
    sim::StepRecord r;
    r.step = k;
    r.t = s->second.sim_time_s();
    r.x = service::stateOf(s->second);
    r.optimizer = optimizer;
    r.u_cmd = model::ThrustVec::Zero(n_);
    r.u_applied = model::ThrustVec::Zero(n_);
    if (const auto d = disturbances_.find(k); d != disturbances_.end()) r.tau_e = service::vec6(d->second.tau_e());
    if (const auto st = statuses_.find(k); st != statuses_.end()) {
      eta_d = service::vec6(st->second.eta_d());
      r.iterations = st->second.iterations();
      r.cost = st->second.cost();
      r.contraction_margin = st->second.contraction_margin();
      r.disturbance_estimate = service::vec6(st->second.disturbance_estimate());
    }
    r.eta_d = eta_d;
    if (const auto c = commands_.find(k); c != commands_.end()) {
      r.mode = c->second.mode() == 1 ? control::CommandMode::kWrench : control::CommandMode::kThrust;
      r.u_cmd = service::thrustOf(c->second.thrust(), n_);
      r.law = static_cast<control::ActiveLaw>(c->second.law());
      r.status = static_cast<control::StepStatus>(c->second.status());
      r.solve_ms = c->second.solve_time_ms();
      r.step_ms = r.solve_ms;
      r.solved = r.law == control::ActiveLaw::kOptimizer;
    } else {
      r.law = control::ActiveLaw::kHold;  // no command for this step (the controller was gone)
      r.optimizer = false;
    }
    if (const auto a = actuators_.find(k); a != actuators_.end()) held = service::thrustOf(a->second.thrust(), n_);
    r.u_applied = held;
    if (const auto h = healths_.find(k); h != healths_.end()) {
      for (int i = 0; i < n_; ++i) healthy[static_cast<size_t>(i)] = h->second.healthy()[static_cast<size_t>(i)];
    }
    r.healthy = healthy;
    out.push_back(std::move(r));
  }
  const auto f = states_.find(total);
  *have_final = f != states_.end();
  *final_state = *have_final ? service::stateOf(f->second) : (out.empty() ? model::State::Zero() : out.back().x);
  return out;
}

}  // namespace holdfast::cli
