#include "services/common/link_messages.h"

#include <algorithm>

namespace holdfast::service {

namespace {

// The fields both status types have, by name, in either direction.
template <typename From, typename To>
void common(const From& f, To& t) {
  t.step(f.step());
  t.sim_time_s(f.sim_time_s());
  t.law(f.law());
  t.status(f.status());
  t.vehicle_mode(f.vehicle_mode());
  t.failsafe_action(f.failsafe_action());
  t.eta_d(f.eta_d());
  t.target(f.target());
  t.setpoint_sequence(f.setpoint_sequence());
  t.setpoint_epoch(f.setpoint_epoch());
  t.holding_last_setpoint(f.holding_last_setpoint());
  t.vehicle_mode_label(f.vehicle_mode_label());
  t.failsafes_active(f.failsafes_active());
  t.command_source(f.command_source());
  t.command_epoch(f.command_epoch());
  t.command_sequence(f.command_sequence());
  t.command_kind(f.command_kind());
  t.command_applied(f.command_applied());
  t.refusal_code(f.refusal_code());
  t.refusal_field(f.refusal_field());
  t.refusal_reason(f.refusal_reason());
}

}  // namespace

msg::LinkControllerStatus linkStatusOf(const msg::ControllerStatus& s) {
  msg::LinkControllerStatus l;
  common(s, l);
  l.solve_time_ms(static_cast<float>(s.solve_time_ms()));
  l.fallbacks(static_cast<uint32_t>(s.fallbacks()));
  l.deadline_misses(static_cast<uint32_t>(s.deadline_misses()));
  l.setpoint_age_s(static_cast<float>(s.setpoint_age_s()));
  l.refusals(static_cast<uint32_t>(s.refusals()));
  return l;
}

msg::ControllerStatus controllerStatusOf(const msg::LinkControllerStatus& l) {
  msg::ControllerStatus s;
  common(l, s);
  s.solve_time_ms(l.solve_time_ms());
  s.fallbacks(l.fallbacks());
  s.deadline_misses(l.deadline_misses());
  s.setpoint_age_s(l.setpoint_age_s());
  s.refusals(l.refusals());
  return s;
}

msg::LinkAllocatorStatus linkStatusOf(const msg::AllocatorStatus& s) {
  msg::LinkAllocatorStatus l;
  l.step(s.step());
  const int n = std::min<int>(s.thruster_count(), 16);
  l.thruster_count(static_cast<uint8_t>(n));
  uint16_t sat = 0, failed = 0;
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    l.thrust().push_back(static_cast<float>(s.thrust()[k]));
    if (s.saturated()[k]) sat = static_cast<uint16_t>(sat | (1u << i));
    if (!s.healthy()[k]) failed = static_cast<uint16_t>(failed | (1u << i));
  }
  l.saturated_mask(sat);
  l.failed_mask(failed);
  l.vehicle_mode(s.vehicle_mode());
  l.estop_latched(s.estop_latched());
  l.rank(s.rank());
  l.timeouts(static_cast<uint32_t>(s.timeouts()));
  l.lost_dof(s.lost_dof());
  return l;
}

msg::AllocatorStatus allocatorStatusOf(const msg::LinkAllocatorStatus& l) {
  msg::AllocatorStatus s;
  s.step(l.step());
  const int n = std::min<int>({l.thruster_count(), 16, static_cast<int>(l.thrust().size())});
  s.thruster_count(static_cast<uint8_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    s.thrust()[k] = l.thrust()[k];
    s.saturated()[k] = (l.saturated_mask() >> i) & 1u;
    s.healthy()[k] = ((l.failed_mask() >> i) & 1u) == 0;
  }
  s.vehicle_mode(l.vehicle_mode());
  s.estop_latched(l.estop_latched());
  s.rank(l.rank());
  s.timeouts(l.timeouts());
  s.lost_dof(l.lost_dof());
  return s;
}

}  // namespace holdfast::service
