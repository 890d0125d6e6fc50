#include "services/common/vehicle_view.h"

#include <algorithm>
#include <cmath>

#include "common/model/dynamics.h"
#include "common/util/json.h"

namespace holdfast::service {

void VehicleView::received(Clock::time_point at) {
  if (last_rx) {
    const double gap = std::chrono::duration<double>(at - *last_rx).count();
    longest_gap_s = std::max(longest_gap_s, gap);
    if (gap > link_timeout_s) ++outages;
  }
  if (!last_rx || at > *last_rx) last_rx = at;
}

void VehicleView::add(const msg::ControllerStatus& s, Clock::time_point at) {
  status = s;
  ++status_rx;
  received(at);
}

void VehicleView::add(const msg::AllocatorStatus& a, Clock::time_point at) {
  alloc = a;
  ++alloc_rx;
  received(at);
}

void VehicleView::add(const msg::VehicleState& v, Clock::time_point at) {
  state = v;
  state_arrived = at;
  ++state_rx;
  received(at);
}

void VehicleView::add(const msg::Event& e, Clock::time_point at) {
  events.push_back(e);
  while (events.size() > kMaxEvents) events.pop_front();
  ++events_rx;
  received(at);
}

double VehicleView::linkAge(Clock::time_point now) const {
  return last_rx ? std::chrono::duration<double>(now - *last_rx).count() : std::nan("");
}

const char* VehicleView::link(Clock::time_point now) const {
  return !last_rx ? "no data" : (linkAge(now) > link_timeout_s ? "lost" : "ok");
}

const char* lawName(int code) { return code <= 2 ? control::toString(static_cast<control::ActiveLaw>(code)) : "?"; }
const char* statusName(int code) { return code <= 7 ? control::toString(static_cast<control::StepStatus>(code)) : "?"; }

namespace {

template <typename A>
void array(JsonWriter& j, const char* key, const A& a, size_t n) {
  j.key(key).beginArray();
  for (size_t i = 0; i < n && i < a.size(); ++i) j.value(a[i]);
  j.endArray();
}

}  // namespace

std::string snapshotJson(const VehicleView& m, Clock::time_point now, bool full) {
  JsonWriter j;
  j.beginObject();
  if (full) j.field("wall_ns", wallNanos());
  j.field("link", m.link(now));
  j.field("link_age_s", m.linkAge(now)).field("link_outages", m.outages).field("longest_gap_s", m.longest_gap_s);
  j.field("status_received", m.status_rx).field("telemetry_received", m.state_rx).field("allocator_received", m.alloc_rx);
  if (m.status) {
    const auto& s = *m.status;
    j.field("step", s.step()).field("sim_time_s", s.sim_time_s());
    j.field("law", lawName(s.law())).field("status", statusName(s.status()));
    j.field("solve_ms", s.solve_time_ms()).field("fallbacks", s.fallbacks()).field("deadline_misses", s.deadline_misses());
    j.field("setpoint_sequence", static_cast<long long>(s.setpoint_sequence())).field("setpoint_age_s", s.setpoint_age_s());
    j.field("holding_last_setpoint", s.holding_last_setpoint());
    j.field("vehicle_mode", s.vehicle_mode_label().to_string()).field("failsafes_active", s.failsafes_active().to_string());
    j.field("refusals", s.refusals()).field("last_refusal", s.refusal_code().to_string());
    j.field("last_refusal_field", s.refusal_field().to_string()).field("last_refusal_reason", s.refusal_reason().to_string());
    array(j, "eta_d", s.eta_d(), 6);
    array(j, "target", s.target(), 6);  // where the reference goes: the setpoint, a failsafe's goto or surface
    if (full) {
      // The reference over the horizon, stage-major (N + 1) x 6: x, y, z of each stage.
      j.key("reference_xyz").beginArray();
      const auto& p = s.reference_preview();
      for (size_t k = 0; k + 5 < p.size(); k += 6) j.beginArray().value(p[k]).value(p[k + 1]).value(p[k + 2]).endArray();
      j.endArray();
    }
  }
  if (m.state) {
    const model::State x = stateOf(*m.state);
    j.key("eta").beginArray();
    for (int i = 0; i < 6; ++i) j.value(x(i));
    j.endArray();
    if (full) {
      j.field("state_step", m.state->step()).field("state_sim_time_s", m.state->sim_time_s());
      // How old the newest state is: since it arrived here, and since the
      // plant stamped it (its steady clock: meaningful on one host only, as
      // in SIL; omitted when implausible).
      const double rx_ms = std::chrono::duration<double, std::milli>(now - m.state_arrived).count();
      const double stamp_ms = static_cast<double>(steadyNanos() - m.state->stamp_ns()) / 1e6;
      j.field("state_rx_age_ms", rx_ms);
      if (stamp_ms >= rx_ms && stamp_ms < rx_ms + 1000.0) j.field("state_stamp_age_ms", stamp_ms);
    }
    if (m.status) {
      const model::Vec6 e = model::poseError(x.head<6>(), vec6(m.status->eta_d()));
      j.field("position_error_m", e.head<3>().norm()).field("attitude_error_rad", e.tail<3>().norm());
    }
  }
  if (m.alloc) {
    const auto& a = *m.alloc;
    const size_t n = std::min<size_t>(a.thruster_count(), 16);
    int saturated = 0, failed = 0;
    array(j, "thrust_n", a.thrust(), n);
    for (size_t i = 0; i < n; ++i) {
      saturated += a.saturated()[i] ? 1 : 0;
      failed += a.healthy()[i] ? 0 : 1;
    }
    j.field("thrusters", static_cast<long long>(n)).field("saturated", saturated).field("failed", failed);
    j.field("allocation_rank", a.rank());
    if (full) {
      array(j, "thruster_saturated", a.saturated(), n);
      array(j, "thruster_healthy", a.healthy(), n);
      j.field("estop_latched", a.estop_latched()).field("lost_dof", a.lost_dof().to_string());
    }
  }
  if (full) {
    j.key("events").beginArray();
    for (const auto& e : m.events) {
      j.beginObject().field("t_s", e.t_s()).field("step", e.step()).field("kind", e.kind().to_string());
      j.field("detail", e.detail().to_string()).field("vehicle_mode", e.vehicle_mode().to_string()).endObject();
    }
    j.endArray();
  }
  j.endObject();
  return j.str();
}

}  // namespace holdfast::service
