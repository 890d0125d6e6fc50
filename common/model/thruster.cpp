#include "common/model/thruster.h"

#include <algorithm>
#include <cmath>

namespace holdfast::model {

namespace {

// Linear interpolation in a table with increasing x, clamped at the ends.
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double v) {
  if (v <= x.front()) return y.front();
  if (v >= x.back()) return y.back();
  const auto it = std::upper_bound(x.begin(), x.end(), v);
  const size_t i = static_cast<size_t>(it - x.begin());
  const double f = (v - x[i - 1]) / (x[i] - x[i - 1]);
  return y[i - 1] + f * (y[i] - y[i - 1]);
}

}  // namespace

double ThrusterSpec::thrustFromEsc(double esc_us) const {
  const double us = std::clamp(esc_us, esc_min_us, esc_max_us);
  const double mirrored = direction < 0 ? 2.0 * esc_neutral_us - us : us;
  return interpolate(curve.esc_us, curve.thrust_n, mirrored);
}

double ThrusterSpec::escForThrust(double thrust_n) const {
  double curve_us = esc_neutral_us;
  if (thrust_n > 0.0) {
    // The forward branch: the first point where the curve rises above zero.
    size_t i = 0;
    while (i + 1 < curve.thrust_n.size() && curve.thrust_n[i + 1] <= 0.0) ++i;
    if (thrust_n >= curve.thrust_n.back()) {
      curve_us = curve.esc_us.back();
    } else {
      for (size_t j = i; j + 1 < curve.thrust_n.size(); ++j) {
        if (thrust_n <= curve.thrust_n[j + 1]) {
          const double f = (thrust_n - curve.thrust_n[j]) / (curve.thrust_n[j + 1] - curve.thrust_n[j]);
          curve_us = curve.esc_us[j] + f * (curve.esc_us[j + 1] - curve.esc_us[j]);
          break;
        }
      }
    }
  } else if (thrust_n < 0.0) {
    // The reverse branch, from the last point still below zero downwards.
    size_t i = curve.thrust_n.size() - 1;
    while (i > 0 && curve.thrust_n[i - 1] >= 0.0) --i;
    if (thrust_n <= curve.thrust_n.front()) {
      curve_us = curve.esc_us.front();
    } else {
      for (size_t j = i; j > 0; --j) {
        if (thrust_n >= curve.thrust_n[j - 1]) {
          const double f = (thrust_n - curve.thrust_n[j]) / (curve.thrust_n[j - 1] - curve.thrust_n[j]);
          curve_us = curve.esc_us[j] + f * (curve.esc_us[j - 1] - curve.esc_us[j]);
          break;
        }
      }
    }
  }
  const double us = direction < 0 ? 2.0 * esc_neutral_us - curve_us : curve_us;
  return std::clamp(us, esc_min_us, esc_max_us);
}

double ThrusterSpec::maxForwardN() const {
  return std::max(thrustFromEsc(esc_min_us), thrustFromEsc(esc_max_us));
}

double ThrusterSpec::maxReverseN() const {
  return std::min(thrustFromEsc(esc_min_us), thrustFromEsc(esc_max_us));
}

std::string ThrusterSpec::problem() const {
  const auto& x = curve.esc_us;
  const auto& y = curve.thrust_n;
  if (x.size() < 3 || x.size() != y.size()) return "the curve needs the same number (>= 3) of esc_us and thrust_n points";
  for (size_t i = 1; i < x.size(); ++i) {
    if (!(x[i] > x[i - 1])) return "curve esc_us must increase strictly (point " + std::to_string(i) + ")";
    if (y[i] < y[i - 1]) return "curve thrust_n must not decrease (point " + std::to_string(i) + ")";
  }
  if (!(y.front() < 0.0 && y.back() > 0.0)) return "the curve must give reverse thrust at its start and forward at its end";
  if (!(esc_min_us < esc_neutral_us && esc_neutral_us < esc_max_us)) return "esc range must be min < neutral < max";
  if (std::abs(thrustFromEsc(esc_neutral_us)) > 1e-12) return "the curve must give zero thrust at neutral";
  if (!(time_constant_s >= 0.0)) return "time constant must be >= 0";
  if (direction != 1 && direction != -1) return "direction must be 1 or -1";
  return "";
}

ThrusterBank::ThrusterBank(std::vector<ThrusterSpec> specs) : specs_(std::move(specs)) {
  thrust_ = ThrustVec::Zero(size());
}

void ThrusterBank::advance(double h, const ThrustVec& esc_us) {
  for (int i = 0; i < size(); ++i) {
    const ThrusterSpec& s = specs_[static_cast<size_t>(i)];
    const double target = s.thrustFromEsc(esc_us(i));
    const double a = s.time_constant_s > 0.0 ? std::exp(-h / s.time_constant_s) : 0.0;
    thrust_(i) = target + (thrust_(i) - target) * a;
  }
}

}  // namespace holdfast::model
