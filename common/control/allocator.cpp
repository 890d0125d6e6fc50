#include "common/control/allocator.h"

#include <algorithm>
#include <cmath>

namespace holdfast::control {

Allocator::Allocator(AllocatorOptions options) : options_(std::move(options)) {
  last_ = ThrustVec::Zero(options_.s.cols());
  setHealth(std::vector<bool>(static_cast<size_t>(options_.s.cols()), true));
}

void Allocator::setHealth(const std::vector<bool>& healthy) {
  const Eigen::Index n = options_.s.cols();
  healthy_.assign(static_cast<size_t>(n), true);
  for (size_t i = 0; i < healthy.size() && i < healthy_.size(); ++i) healthy_[i] = healthy[i];
  s_health_ = model::withHealth(options_.s, healthy_);
  lower_ = options_.lower_n.size() == n ? options_.lower_n : ThrustVec::Constant(n, -options_.u_max);
  upper_ = options_.upper_n.size() == n ? options_.upper_n : ThrustVec::Constant(n, options_.u_max);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!healthy_[static_cast<size_t>(i)]) lower_(i) = upper_(i) = 0.0;
  }
}

void Allocator::failThruster(int index) {
  if (index < 0 || index >= thrusters()) return;
  std::vector<bool> h = healthy_;
  h[static_cast<size_t>(index)] = false;
  setHealth(h);
}

ActuatorOutput Allocator::apply(CommandMode mode, const ThrustVec& thrust, const Vec6& wrench) {
  if (mode == CommandMode::kWrench) {
    return limit(model::allocateBounded(s_health_, wrench, lower_, upper_).u, wrench);
  }
  if (thrust.size() != options_.s.cols() || !thrust.allFinite()) return timeout();
  return limit(thrust, s_health_ * thrust);
}

ActuatorOutput Allocator::limit(const ThrustVec& requested, const Vec6& requested_wrench) {
  const Eigen::Index n = options_.s.cols();
  ActuatorOutput out;
  out.u = ThrustVec::Zero(n);
  out.saturated.assign(static_cast<size_t>(n), false);
  const double max_step = options_.slew_rate_n_per_s * options_.sample_period_s;
  for (Eigen::Index i = 0; i < n; ++i) {
    double u = std::clamp(requested(i), lower_(i), upper_(i));
    bool sat = u != requested(i) || (lower_(i) < upper_(i) && (u >= upper_(i) || u <= lower_(i)));
    const double lo = last_(i) - max_step, hi = last_(i) + max_step;
    if (u < lo || u > hi) {
      u = std::clamp(u, lo, hi);
      sat = true;
    }
    out.u(i) = u;
    out.saturated[static_cast<size_t>(i)] = sat;
  }
  out.unallocated = requested_wrench - options_.s * out.u;
  last_ = out.u;
  out.esc_us = escFor(out.u);
  return out;
}

ActuatorOutput Allocator::timeout() {
  ActuatorOutput out;
  out.u = ThrustVec::Zero(options_.s.cols());
  out.saturated.assign(static_cast<size_t>(options_.s.cols()), false);
  out.timed_out = true;
  last_ = out.u;
  out.esc_us = escFor(out.u);
  return out;
}

ActuatorOutput Allocator::neutral() {
  ActuatorOutput out = timeout();
  out.timed_out = false;
  return out;
}

ThrustVec Allocator::escFor(const ThrustVec& u) const {
  ThrustVec esc(static_cast<Eigen::Index>(options_.esc.size()));
  for (size_t i = 0; i < options_.esc.size() && static_cast<Eigen::Index>(i) < u.size(); ++i) {
    esc(static_cast<Eigen::Index>(i)) = options_.esc[i].escForThrust(u(static_cast<Eigen::Index>(i)));
  }
  return esc;
}

ActuatorOutput Allocator::hold() const {
  ActuatorOutput out;
  out.u = last_;
  out.esc_us = escFor(last_);
  out.saturated.assign(static_cast<size_t>(options_.s.cols()), false);
  return out;
}

void CommandWatchdog::onState(long long step, Time arrived) {
  newest_ = std::max(newest_, step);
  if (step > answered_ && !pending_) {
    pending_ = true;
    oldest_pending_ = arrived;
  }
}

void CommandWatchdog::onCommand(long long step, Time at) {
  last_command_ = at;
  last_command_step_ = std::max(last_command_step_, step);
  have_command_ = true;
}

void CommandWatchdog::answered(long long step) {
  answered_ = std::max(answered_, step);
  pending_ = newest_ > answered_;
}

CommandWatchdog::Action CommandWatchdog::due(Time now, bool controller_alive, long long* step) const {
  if (!pending_) return Action::kWait;
  *step = newest_;
  if (lockstep_) {
    if (controller_alive) return Action::kWait;
    const bool within = have_command_ && newest_ - last_command_step_ < timeout_steps_;
    return within ? Action::kHold : Action::kZero;
  }
  const Time since = have_command_ ? last_command_ : oldest_pending_;
  return now - since > timeout_ ? Action::kZero : Action::kWait;
}

}  // namespace holdfast::control
