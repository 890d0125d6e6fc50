#include "services/common/operator_link.h"

#include <algorithm>

namespace holdfast::service {

CommandEcho::CommandEcho(ops::CommandKind kind, const std::string& source, uint64_t epoch)
    : kind_(kind), have_status_(kind == ops::CommandKind::kEstop) {
  c_.kind(static_cast<uint8_t>(kind));
  c_.source(source);
  c_.epoch(epoch);
  c_.step(-1);
}

std::optional<msg::OperatorCommand> CommandEcho::due(Clock::time_point now, bool matched, uint64_t* sequence) {
  if (done() || !have_status_ || !matched || now < next_send_) return std::nullopt;
  c_.sequence_number(*sequence);
  c_.stamp_ns(wallNanos());
  if (sent_sequences_.empty()) first_sent_ = now;
  sent_sequences_.push_back((*sequence)++);
  next_send_ = now + std::chrono::milliseconds(estop() ? 200 : 1000);
  return c_;
}

void CommandEcho::observeAllocator(const msg::AllocatorStatus& a) {
  if (a.estop_latched()) allocator_latched_ = true;
}

void CommandEcho::observe(const msg::ControllerStatus& st) {
  have_status_ = true;
  if (echoed_) return;
  status_ = st;
  const bool mine =
      std::find(sent_sequences_.begin(), sent_sequences_.end(), st.command_sequence()) != sent_sequences_.end();
  if (mine && st.command_source().to_string() == c_.source().to_string() && st.command_epoch() == c_.epoch() && st.command_kind() == c_.kind()) {
    echoed_ = true;
    applied_ = st.command_applied();
  }
}

SetpointEcho::SetpointEcho(const msg::Setpoint& sp, const std::optional<msg::ControllerStatus>& before)
    : sequence_(sp.sequence_number()),
      epoch_(sp.epoch()),
      refusals_before_(before ? before->refusals() : -1),
      repeat_(before && before->setpoint_epoch() == sp.epoch() && before->setpoint_sequence() >= sp.sequence_number()) {
  if (before) status_ = *before;
}

void SetpointEcho::observe(const msg::ControllerStatus& st) {
  if (echoed_ || refused_) return;
  status_ = st;
  echoed_ = !repeat_ && st.setpoint_epoch() == epoch_ && st.setpoint_sequence() >= sequence_;
  if (!echoed_ && refusals_before_ >= 0 && st.refusals() > refusals_before_ && st.refusal_field().to_string() != "vehicle_mode") {
    refused_ = true;
    refusal_ = st.refusal_code().to_string() + " (" + st.refusal_field().to_string() + "): " + st.refusal_reason().to_string();
  }
}

msg::Setpoint makeSetpoint(const Vec6& eta, const std::string& source, uint64_t epoch, uint32_t sequence,
                           const std::optional<msg::ControllerStatus>& last) {
  msg::Setpoint sp;
  sp.step(last ? last->step() : 0);
  sp.sim_time_s(last ? last->sim_time_s() : 0.0);
  sp.sequence_number(sequence);
  put(sp.eta_d(), eta);
  sp.source(source);
  sp.epoch(epoch);
  sp.stamp_ns(wallNanos());
  return sp;
}

msg::OperatorCommand makeHeartbeat(const std::string& source, uint64_t epoch, uint64_t sequence) {
  msg::OperatorCommand hb;
  hb.kind(static_cast<uint8_t>(ops::CommandKind::kHeartbeat));
  hb.source(source);
  hb.epoch(epoch);
  hb.step(-1);
  hb.sequence_number(sequence);
  hb.stamp_ns(wallNanos());
  return hb;
}

uint64_t bootEpoch() { return static_cast<uint64_t>(wallNanos()); }

}  // namespace holdfast::service
