// Guidance (issue #12): a third-order reference model per degree of
// freedom (pose r, velocity r', acceleration r''), as DP systems use, turning
// a new setpoint into a smooth reference with speed, acceleration and jerk
// limits instead of a step. The velocity follows the speed wanted at the
// current distance e to the target,
//   min(v_max, sqrt(2 * 0.6 a_max |e|), w |e|),
// through a critically damped loop (poles at -2w near the target) whose
// acceleration is clamped to a_max and moves at most 4 a_max w per second:
// no overshoot, no speed above v_max, continuous acceleration. (Fossen's
// linear third-order filter with saturations on r' and r'' was tried first:
// clamping r' onto a braking curve made r'' jump and a 20 m step overshoot
// by 1 cm.) Angles: the error is wrapped, so the reference turns the short
// way. Pure (no clocks): the caller steps it once per control period.
#pragma once

#include <vector>

#include "common/model/types.h"

namespace holdfast::ops {

struct ReferenceLimits {
  bool enabled = false;               // off: the reference is the setpoint (a step)
  model::Vec6 natural_frequency = model::Vec6::Constant(0.5);  // rad/s
  model::Vec6 max_speed = model::Vec6::Constant(0.5);          // m/s, rad/s
  model::Vec6 max_accel = model::Vec6::Constant(0.2);          // m/s^2, rad/s^2
};

class ReferenceModel {
 public:
  ReferenceModel(const ReferenceLimits& limits, double dt);

  // Start at a pose, at rest (arming, recovery to "hold here").
  void reset(const model::Vec6& eta);
  // One period towards the target; returns the reference pose.
  const model::Vec6& step(const model::Vec6& target);
  // The reference over a horizon: stage 0 is now, stage i is i periods
  // ahead, the target held (the MPC's preview). Does not change the state.
  void preview(const model::Vec6& target, int stages, std::vector<model::Vec6>* out) const;

  const model::Vec6& pose() const { return r_; }
  const model::Vec6& velocity() const { return v_; }
  const model::Vec6& acceleration() const { return a_; }
  bool enabled() const { return limits_.enabled; }

 private:
  struct State {
    model::Vec6 r, v, a;
  };
  void advance(State* s, const model::Vec6& target) const;

  ReferenceLimits limits_;
  double dt_;
  int substeps_;
  model::Vec6 r_ = model::Vec6::Zero(), v_ = model::Vec6::Zero(), a_ = model::Vec6::Zero();
};

}  // namespace holdfast::ops
