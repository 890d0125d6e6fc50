#include "common/model/disturbance.h"

#include <cmath>
#include <numbers>

namespace holdfast::model {

DisturbanceGenerator::DisturbanceGenerator(DisturbanceParams params, double sample_period_s)
    : p_(std::move(params)), dt_(sample_period_s), rng_(p_.seed * 0x9E3779B97F4A7C15ull + 1) {
  if (p_.kind == "gauss_markov") {
    for (int i = 0; i < 6; ++i) bias_(i) = p_.gm_sigma(i) * gaussian();  // stationary start
  }
}

// splitmix64 and Box-Muller: the same sequence on every platform for a seed.
double DisturbanceGenerator::gaussian() {
  if (have_spare_) {
    have_spare_ = false;
    return spare_;
  }
  const auto uniform = [this] {
    std::uint64_t z = (rng_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return (static_cast<double>(z >> 11) + 0.5) * (1.0 / 9007199254740992.0);  // (0, 1)
  };
  const double u1 = uniform(), u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1)), a = 2.0 * std::numbers::pi * u2;
  spare_ = r * std::sin(a);
  have_spare_ = true;
  return r * std::cos(a);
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
  for (int i = 0; i < 6; ++i) bias_(i) = a * bias_(i) + p_.gm_sigma(i) * s * gaussian();
  return out;
}

}  // namespace holdfast::model
