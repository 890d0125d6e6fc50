// Disturbance observer (feedforward `observer`): estimates the generalised
// force the model does not explain, from the measured motion and the thrust
// that was actually applied (paper-notes "Feedforward": tau_E is not
// measurable, section 5). Each sample it predicts the state with the model
// and the current estimate, and low-pass filters the residual force
//   d = d_hat + M (nu_measured - nu_predicted) / mu
// with bandwidth L: d_hat += (1 - exp(-L mu)) (d - d_hat). The estimate is kept
// in the inertial frame, where a current is constant while the vehicle turns.
#pragma once

#include "common/model/dynamics.h"

namespace holdfast::control {

using model::Vec6;

class DisturbanceObserver {
 public:
  DisturbanceObserver(model::VehicleParams model, model::AllocMatrix s, double bandwidth_rad_s,
                      double sample_period_s);

  // One sample: x_prev, the thrust applied over it, and the state that followed.
  void update(const model::State& x_prev, const model::ThrustVec& u_applied, const model::State& x_now);

  const Vec6& estimateInertial() const { return estimate_inertial_; }
  Vec6 estimateBody(const Vec6& eta) const { return model::inertialToBody<double>(eta, estimate_inertial_); }
  void setEstimate(const Vec6& inertial) { estimate_inertial_ = inertial; }
  void reset() { estimate_inertial_.setZero(); }

 private:
  model::VehicleParams model_;
  model::AllocMatrix s_;
  double mu_;
  double gain_;
  Vec6 estimate_inertial_ = Vec6::Zero();
};

}  // namespace holdfast::control
