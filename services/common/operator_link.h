// The topside's half of an operator command (issue #12) and of a setpoint:
// what to write, when to write it again, and how the vehicle's controller
// status answers it (echo, refusal). Shared by the one-shot CLI tools
// (`holdfast arm`, `holdfast setpoint`) and the long-lived station (issue
// #13), so that both tell an echo from a refusal the same way.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/ops/vehicle_mode.h"
#include "services/common/messages.h"

namespace holdfast::service {

using Clock = std::chrono::steady_clock;

// arm, disarm, estop or reset from (source, epoch). The topic is volatile,
// and the reader that matched first may be a logger's, so a command not yet
// echoed (an E-stop: not yet latched by the allocator too) is written again,
// an E-stop every 200 ms and anything else every second, each time with a new
// sequence: never a repeat the vehicle would refuse as stale.
class CommandEcho {
 public:
  CommandEcho(ops::CommandKind kind, const std::string& source, uint64_t epoch);
  // The sample to write now, or none: not before the vehicle's status has
  // been seen (an E-stop does not wait for it) and a reader matched. It
  // takes *sequence and increments it: the source's counter, shared by every
  // command it has in flight.
  std::optional<msg::OperatorCommand> due(Clock::time_point now, bool matched, uint64_t* sequence);
  // Reads one controller status: the echo of one of ours, if it is.
  void observe(const msg::ControllerStatus& st);
  // Reads one allocator status. An E-stop has two latches on the vehicle,
  // the controller's mode and the allocator's own (neutral output whatever
  // the controller says, across a controller restart), and the topic is
  // volatile: an allocator whose reader matched after the controller's had
  // none of it. So an E-stop is written again until both have it.
  void observeAllocator(const msg::AllocatorStatus& a);
  bool sent() const { return !sent_sequences_.empty(); }
  bool echoed() const { return echoed_; }
  bool applied() const { return applied_; }
  bool allocatorLatched() const { return allocator_latched_; }
  // Answered: echoed (applied or refused), and an applied E-stop latched by
  // the allocator too.
  bool done() const { return echoed_ && (!estop() || !applied_ || allocator_latched_); }
  bool estop() const { return kind_ == ops::CommandKind::kEstop; }
  ops::CommandKind kind() const { return kind_; }
  Clock::time_point firstSentAt() const { return first_sent_; }
  uint64_t lastSequence() const { return sent_sequences_.empty() ? 0 : sent_sequences_.back(); }
  // The status that echoed it (or the last one seen).
  const msg::ControllerStatus& status() const { return status_; }

 private:
  ops::CommandKind kind_;
  msg::OperatorCommand c_;
  bool have_status_;
  bool echoed_ = false, applied_ = false, allocator_latched_ = false;
  std::vector<uint64_t> sent_sequences_;
  Clock::time_point first_sent_{}, next_send_{};
  msg::ControllerStatus status_;
};

// A setpoint from (source, epoch, sequence): echoed when the vehicle's status
// names it as the setpoint in use; refused when the vehicle's refusal count
// rises after it was sent (a refusal of the mode, not the setpoint, does not
// count). A repeat of the (epoch, sequence) in use can only be refused.
class SetpointEcho {
 public:
  // `before`: the last status seen before sending (none: refusals cannot be told).
  SetpointEcho(const msg::Setpoint& sp, const std::optional<msg::ControllerStatus>& before);
  void observe(const msg::ControllerStatus& st);
  bool echoed() const { return echoed_; }
  bool refused() const { return refused_; }
  const std::string& refusal() const { return refusal_; }  // "code (field): reason"
  const msg::ControllerStatus& status() const { return status_; }

 private:
  uint32_t sequence_;
  uint64_t epoch_;
  long long refusals_before_;
  bool repeat_;
  bool echoed_ = false, refused_ = false;
  std::string refusal_;
  msg::ControllerStatus status_;
};

// A setpoint sample for `eta` (already checked: ops::parseSetpoint).
msg::Setpoint makeSetpoint(const Vec6& eta, const std::string& source, uint64_t epoch, uint32_t sequence,
                           const std::optional<msg::ControllerStatus>& last);

// The operator heartbeat the vehicle's link failsafe watches.
msg::OperatorCommand makeHeartbeat(const std::string& source, uint64_t epoch, uint64_t sequence);

// A tool's boot epoch: a restarted tool is a new source (docs/operations.md).
uint64_t bootEpoch();

}  // namespace holdfast::service
