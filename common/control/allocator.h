// Actuator safety, owned by the allocator (architecture.md): thrust or wrench
// in, actuator command out. Limits, slew rate, bounded allocation for
// wrenches, a thruster health mask, and zero thrust when no fresh command
// arrived (the caller decides freshness on its own clock). Pure: no clocks.
#pragma once

#include <chrono>
#include <vector>

#include "common/control/controller.h"
#include "common/model/allocation.h"

namespace holdfast::control {

struct AllocatorOptions {
  model::AllocMatrix s;
  double u_max = 8.0;
  double slew_rate_n_per_s = 400.0;
  double sample_period_s = 0.02;
};

struct ActuatorOutput {
  ThrustVec u;                       // applied, after limits and slew
  std::vector<bool> saturated;       // at the limit, clipped or slew-limited
  Vec6 unallocated = Vec6::Zero();   // requested generalised force minus what S u gives
  bool timed_out = false;            // no fresh command: zero thrust
};

class Allocator {
 public:
  explicit Allocator(AllocatorOptions options);

  // A fresh command from the controller.
  ActuatorOutput apply(CommandMode mode, const ThrustVec& thrust, const Vec6& wrench);
  // No fresh command within the timeout: zero thrust at once (not slewed).
  ActuatorOutput timeout();

  void setHealth(const std::vector<bool>& healthy);
  void failThruster(int index);
  const std::vector<bool>& health() const { return healthy_; }
  const ThrustVec& last() const { return last_; }
  const AllocatorOptions& options() const { return options_; }
  int thrusters() const { return static_cast<int>(options_.s.cols()); }

 private:
  ActuatorOutput limit(const ThrustVec& requested, const Vec6& requested_wrench);
  AllocatorOptions options_;
  std::vector<bool> healthy_;
  model::AllocMatrix s_health_;
  ThrustVec lower_, upper_;
  ThrustVec last_;
};

// When the allocator must command zero thrust: no fresh command within the
// timeout. Real time: measured from the last command (a state arrives every
// period anyway). Lockstep: from the later of the last command and the
// arrival of the oldest state still unanswered, so a slow plant step is not
// taken for a dead controller. Before any command (the start of a run), from
// the state. Pure: times are arguments.
class CommandWatchdog {
 public:
  using Time = std::chrono::steady_clock::time_point;
  CommandWatchdog(std::chrono::steady_clock::duration timeout, bool lockstep)
      : timeout_(timeout), lockstep_(lockstep) {}
  void onState(long long step, Time arrived);
  void onCommand(Time at) { last_command_ = at; have_command_ = true; }
  // A step was answered (by a command or a timeout).
  void answered(long long step);
  // True when zero thrust is due now; `step` is the newest unanswered state.
  bool expired(Time now, long long* step) const;
  long long lastAnswered() const { return answered_; }

 private:
  std::chrono::steady_clock::duration timeout_;
  bool lockstep_;
  Time last_command_{};
  bool have_command_ = false;
  long long answered_ = -1;
  long long newest_ = -1;
  bool pending_ = false;
  Time oldest_pending_{};
};

}  // namespace holdfast::control
