// The secondary law omega(lambda) of (19)-(20): a multivariable PID (or PD)
// in the inertial frame, mapped to the body by J(eta)^T, with restoring-force
// compensation and optional disturbance feedforward. Also W (21) and its
// derivative along the model, for the contraction constraint (18).
#pragma once

#include <limits>

#include "common/control/gains.h"
#include "common/model/dynamics.h"

namespace holdfast::control {

using model::State;
using model::VehicleParams;

struct SecondaryLawOptions {
  PidGains gains;
  bool integral = true;  // PID (the LBMPC's omega); false: PD (LMPC, Shi et al. 2023)
  // Clamping anti-windup (paper E5): |Ki_i * integral_i| <= integral_limit_i.
  Vec6 integral_limit = Vec6::Constant(std::numeric_limits<double>::infinity());
  // An axis integrates only while |e_i| < integral_zone_i.
  Vec6 integral_zone = Vec6::Constant(std::numeric_limits<double>::infinity());
};

class SecondaryLaw {
 public:
  SecondaryLaw(VehicleParams model, SecondaryLawOptions options);

  // tau(lambda) = g(eta) - tau_E - J(eta)^T (Kp e + Kd eta_dot + Ki integral), (19)-(20),
  // with e the pose error (angles wrapped) and eta_dot = J(eta) nu. tau_e_body
  // is the disturbance to cancel (zero without feedforward).
  Vec6 wrench(const State& x, const Vec6& eta_d, const Vec6& tau_e_body) const;

  // integral += e * dt (paper E5: a true integral of the error, not the
  // paper's eta~(t) - eta~(0)), with clamping anti-windup: while the law's
  // allocation is saturated an axis only integrates towards zero, and
  // |Ki_i integral_i| never exceeds integral_limit_i. Once per sample, after
  // the command. Axes outside their integral zone do not integrate.
  void integrate(const State& x, const Vec6& eta_d, double dt, bool saturated);

  // W (21) = 1/2 nu^T M nu + 1/2 e^T Kp e + 1/2 I^T Ki I.
  double lyapunov(const State& x, const Vec6& eta_d) const;
  // dW/dlambda . f(lambda, tau_body_total), the two sides of (18) (paper E9):
  // (Kp e)^T J nu + nu^T (tau - C nu - D nu - g) + (Ki I)^T e.
  double lyapunovRate(const State& x, const Vec6& eta_d, const Vec6& tau_body_total) const;

  // Gains of each axis scaled by its controllable share (a thruster failure
  // can leave a degree of freedom the thrusters cannot act on).
  void setAxisShare(const Vec6& share) { share_ = share; }

  // J(eta)^T Ki I: the force the integral supplies (zero for PD).
  Vec6 integralForce(const Vec6& eta) const;
  const Vec6& integral() const { return integral_; }
  void setIntegral(const Vec6& i) { integral_ = i; }
  void reset() { integral_.setZero(); }
  const SecondaryLawOptions& options() const { return options_; }
  const VehicleParams& model() const { return model_; }

 private:
  VehicleParams model_;
  SecondaryLawOptions options_;
  Vec6 integral_ = Vec6::Zero();
  Vec6 integral_bound_;  // |integral_i| <= integral_limit_i / Ki_i
  Vec6 share_ = Vec6::Ones();
};

// J(eta) = blockdiag(R, T) (or (12)'s blockdiag(R, I)) as a matrix.
model::Mat6 kinematicsMatrix(model::Kinematics k, const Vec6& eta);

}  // namespace holdfast::control
