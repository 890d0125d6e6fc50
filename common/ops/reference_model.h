// Guidance (issue #12): a third-order reference model per degree of
// freedom, as DP systems use (Fossen 2011, section 12.1.1), turning a new
// setpoint into a smooth reference with speed and acceleration limits
// instead of a step:
//
//   r''' = w^3 (eta_d - r) - (2 zeta + 1) w^2 r' - (2 zeta + 1) w r'',
//
// with zeta = 1 (critically damped: no overshoot in the linear range), r'
// clamped to the speed limit and r'' to the acceleration limit, and a
// braking bound on r' (|r'| <= sqrt(2 a_max |e|)) so that a long move that
// rides on its speed limit stops without overshooting either. Angles: the
// error is wrapped, so the reference turns the short way. Pure (no clocks):
// the caller steps it once per control period.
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
