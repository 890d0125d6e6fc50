// Actuator safety, owned by the allocator (architecture.md): thrust or wrench
// in, actuator command out. Limits, slew rate, bounded allocation for
// wrenches, a thruster health mask, and zero thrust when no fresh command
// arrived (the caller decides freshness on its own clock). Pure: no clocks.
#pragma once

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

}  // namespace holdfast::control
