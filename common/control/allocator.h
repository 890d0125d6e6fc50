// Actuator safety, owned by the allocator (architecture.md): thrust or wrench
// in, actuator command out. Limits, slew rate, bounded allocation for
// wrenches, a thruster health mask, and zero thrust when no fresh command
// arrived (the caller decides freshness on its own clock). Pure: no clocks.
#pragma once

#include <chrono>
#include <vector>

#include "common/control/controller.h"
#include "common/model/allocation.h"
#include "common/model/thruster.h"

namespace holdfast::control {

struct AllocatorOptions {
  model::AllocMatrix s;
  double u_max = 8.0;
  double slew_rate_n_per_s = 400.0;
  double sample_period_s = 0.02;
  ThrustVec lower_n, upper_n;              // per-thruster limits; empty: -+u_max
  std::vector<model::ThrusterSpec> esc;    // thrust model t200: thrust -> ESC command; empty: ideal
};

struct ActuatorOutput {
  ThrustVec u;                       // applied, after limits and slew
  ThrustVec esc_us;                  // t200: the ESC command for u (neutral on a timeout); ideal: empty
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
  // Neutral output because the vehicle mode allows no thrust (DISARMED,
  // ESTOP, a neutral failsafe): zero thrust, not a timeout.
  ActuatorOutput neutral();
  // Lockstep, controller gone, timeout not reached: the last output again.
  ActuatorOutput hold() const;

  void setHealth(const std::vector<bool>& healthy);
  void failThruster(int index);
  const std::vector<bool>& health() const { return healthy_; }
  const ThrustVec& last() const { return last_; }
  const AllocatorOptions& options() const { return options_; }
  int thrusters() const { return static_cast<int>(options_.s.cols()); }

 private:
  ActuatorOutput limit(const ThrustVec& requested, const Vec6& requested_wrench);
  ThrustVec escFor(const ThrustVec& u) const;
  AllocatorOptions options_;
  std::vector<bool> healthy_;
  model::AllocMatrix s_health_;
  ThrustVec lower_, upper_;
  ThrustVec last_;
};

// When the allocator must answer a step without a fresh command. Pure: times
// and liveness are arguments.
//  * Real time: zero thrust one timeout after the last command, on the
//    monotonic clock (a state arrives every period anyway); before any
//    command, one timeout after the first unanswered state.
//  * Lockstep: no clock at all, so load cannot change the trajectory. The
//    oldest unanswered step waits for its command while the controller is
//    alive (its writer matched and asserting liveliness); once it is gone,
//    each step without a command counts one period: the last command is
//    held for timeout_steps - 1 periods, as the thrusters hold it in real
//    time, then zero thrust. A hung but live controller stalls the run,
//    which the sil supervisor reports (--stall-timeout).
class CommandWatchdog {
 public:
  using Time = std::chrono::steady_clock::time_point;
  enum class Action { kWait, kHold, kZero };
  CommandWatchdog(std::chrono::steady_clock::duration timeout, int timeout_steps, bool lockstep)
      : timeout_(timeout), timeout_steps_(timeout_steps < 1 ? 1 : timeout_steps), lockstep_(lockstep) {}
  void onState(long long step, Time arrived);
  void onCommand(long long step, Time at);
  // A step was answered (by a command, a hold or a timeout).
  void answered(long long step);
  // What is due now for the newest unanswered state (`step`); kHold only in
  // lockstep. `controller_alive` is read in lockstep only, `now` in real time only.
  Action due(Time now, bool controller_alive, long long* step) const;
  long long lastAnswered() const { return answered_; }
  long long newestState() const { return newest_; }
  int timeoutSteps() const { return timeout_steps_; }

 private:
  std::chrono::steady_clock::duration timeout_;
  int timeout_steps_;
  bool lockstep_;
  Time last_command_{};
  long long last_command_step_ = -1;
  bool have_command_ = false;
  long long answered_ = -1;
  long long newest_ = -1;
  bool pending_ = false;
  Time oldest_pending_{};
};

}  // namespace holdfast::control
