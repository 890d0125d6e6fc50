#include "common/control/observer.h"

#include <cmath>

#include "common/model/integrator.h"

namespace holdfast::control {

DisturbanceObserver::DisturbanceObserver(model::VehicleParams model, model::AllocMatrix s,
                                         double bandwidth_rad_s, double sample_period_s)
    : model_(std::move(model)),
      s_(std::move(s)),
      mu_(sample_period_s),
      gain_(1.0 - std::exp(-bandwidth_rad_s * sample_period_s)) {}

void DisturbanceObserver::update(const model::State& x_prev, const model::ThrustVec& u_applied,
                                 const model::State& x_now) {
  if (!x_prev.allFinite() || !x_now.allFinite() || !u_applied.allFinite() || u_applied.size() != s_.cols()) {
    return;
  }
  const Vec6 eta_prev = x_prev.head<6>();
  const Vec6 tau = s_ * u_applied + estimateBody(eta_prev);
  const auto f = [&](const model::State& x) { return model::derivative<double>(model_, x, tau); };
  const model::State predicted = model::rk4Step(f, x_prev, mu_);
  const Vec6 residual_body =
      model_.inertia.cwiseProduct(x_now.tail<6>() - predicted.tail<6>()) / mu_;
  // Back to the inertial frame with the attitude over the sample.
  const model::Mat3 r = model::rotation(eta_prev(3), eta_prev(4), eta_prev(5));
  Vec6 residual;
  residual << r * residual_body.head<3>(), r * residual_body.tail<3>();
  if (!residual.allFinite()) return;
  estimate_inertial_ += gain_ * residual;  // d - d_hat = residual
}

}  // namespace holdfast::control
