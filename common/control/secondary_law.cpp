#include "common/control/secondary_law.h"

#include <algorithm>
#include <cmath>

namespace holdfast::control {

model::Mat6 kinematicsMatrix(model::Kinematics k, const Vec6& eta) {
  model::Mat6 j = model::Mat6::Zero();
  j.block<3, 3>(0, 0) = model::rotation(eta(3), eta(4), eta(5));
  j.block<3, 3>(3, 3) =
      k == model::Kinematics::kFull ? model::eulerRate(eta(3), eta(4)) : model::Mat3::Identity();
  return j;
}

SecondaryLaw::SecondaryLaw(VehicleParams model, SecondaryLawOptions options)
    : model_(std::move(model)), options_(options) {
  for (int i = 0; i < 6; ++i) {
    const double ki = options_.gains.ki(i);
    integral_bound_(i) = (options_.integral && ki > 0.0) ? options_.integral_limit(i) / ki : 0.0;
  }
}

Vec6 SecondaryLaw::wrench(const State& x, const Vec6& eta_d, const Vec6& tau_e_body) const {
  const Vec6 eta = x.head<6>(), nu = x.tail<6>();
  const Vec6 e = model::poseError(eta, eta_d);
  const model::Mat6 j = kinematicsMatrix(model_.kinematics, eta);
  const Vec6 eta_dot = j * nu;
  Vec6 pid = options_.gains.kp.cwiseProduct(e) + options_.gains.kd.cwiseProduct(eta_dot);  // (20)
  if (options_.integral) pid += options_.gains.ki.cwiseProduct(integral_);
  pid = pid.cwiseProduct(share_);
  return model::restoringForce<double>(model_, eta) - tau_e_body - j.transpose() * pid;  // (19)
}

Vec6 SecondaryLaw::integralForce(const Vec6& eta) const {
  if (!options_.integral) return Vec6::Zero();
  return kinematicsMatrix(model_.kinematics, eta).transpose() * options_.gains.ki.cwiseProduct(integral_);
}

void SecondaryLaw::integrate(const State& x, const Vec6& eta_d, double dt, bool saturated) {
  if (!options_.integral) return;
  const Vec6 e = model::poseError(x.head<6>(), eta_d);
  for (int i = 0; i < 6; ++i) {
    if (saturated && e(i) * integral_(i) >= 0.0) continue;  // would wind up further
    if (std::abs(e(i)) >= options_.integral_zone(i)) continue;
    integral_(i) = std::clamp(integral_(i) + e(i) * dt, -integral_bound_(i), integral_bound_(i));
  }
}

double SecondaryLaw::lyapunov(const State& x, const Vec6& eta_d) const {
  const Vec6 e = model::poseError(x.head<6>(), eta_d);
  const Vec6 nu = x.tail<6>();
  double w = 0.5 * nu.dot(model_.inertia.cwiseProduct(nu)) + 0.5 * e.dot(options_.gains.kp.cwiseProduct(e));
  if (options_.integral) w += 0.5 * integral_.dot(options_.gains.ki.cwiseProduct(integral_));
  return w;
}

double SecondaryLaw::lyapunovRate(const State& x, const Vec6& eta_d, const Vec6& tau_body_total) const {
  const Vec6 eta = x.head<6>(), nu = x.tail<6>();
  const Vec6 e = model::poseError(eta, eta_d);
  const Vec6 eta_dot = kinematicsMatrix(model_.kinematics, eta) * nu;
  const Vec6 m_nu_dot = tau_body_total - model::coriolisForce<double>(model_, nu) -
                        model::dampingForce<double>(model_, nu) - model::restoringForce<double>(model_, eta);
  double rate = options_.gains.kp.cwiseProduct(e).dot(eta_dot) + nu.dot(m_nu_dot);
  if (options_.integral) rate += options_.gains.ki.cwiseProduct(integral_).dot(e);
  return rate;
}

}  // namespace holdfast::control
