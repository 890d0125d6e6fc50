#include "common/model/disturbance.h"

#include <cmath>
#include <numbers>

namespace holdfast::model {

DisturbanceGenerator::DisturbanceGenerator(DisturbanceParams params, double sample_period_s)
    : p_(std::move(params)), dt_(sample_period_s), rng_(p_.seed) {
  if (p_.kind == "gauss_markov") {
    for (int i = 0; i < 6; ++i) bias_(i) = p_.gm_sigma(i) * rng_.gaussian();  // stationary start
  }
}

Vec6 DisturbanceGenerator::next() {
  const double t = static_cast<double>(step_) * dt_;
  ++step_;
  if (p_.kind == "none") return Vec6::Zero();
  if (p_.kind == "constant") return p_.mean;
  if (p_.kind == "sinusoidal") {
    Vec6 out = p_.mean;
    for (int i = 0; i < 6; ++i) {
      // A phase per axis so the axes do not move in lockstep.
      out(i) += p_.sin_amplitude(i) * std::sin(2.0 * std::numbers::pi * t / p_.sin_period_s + i * std::numbers::pi / 3.0);
    }
    return out;
  }
  // gauss_markov: b+ = a b + sigma sqrt(1 - a^2) w, a = exp(-dt / T).
  const Vec6 out = p_.mean + bias_;
  const double a = std::exp(-dt_ / p_.gm_time_constant_s);
  const double s = std::sqrt(1.0 - a * a);
  for (int i = 0; i < 6; ++i) bias_(i) = a * bias_(i) + p_.gm_sigma(i) * s * rng_.gaussian();
  return out;
}

}  // namespace holdfast::model
