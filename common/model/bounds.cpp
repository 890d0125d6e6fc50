#include "common/model/bounds.h"

#include <cmath>
#include <limits>

namespace holdfast::model {

namespace {

struct Motion {
  double time = 0.0;
  double distance = 0.0;
  double speed = 0.0;
};

// Full force for t1 seconds from rest (RK4 in time: the speed approaches the
// terminal speed exponentially, which a quadrature in speed cannot resolve
// for long cruises).
Motion accelerate(double t1, const Axis1D& ax) {
  constexpr int kSteps = 4000;
  const double h = t1 / kSteps;
  const auto a = [&](double v) {
    return (ax.force + ax.assist - ax.linear_drag * v - ax.quadratic_drag * v * std::abs(v)) / ax.mass;
  };
  double x = 0.0, v = 0.0;
  for (int i = 0; i < kSteps; ++i) {
    const double k1v = a(v), k1x = v;
    const double k2v = a(v + 0.5 * h * k1v), k2x = v + 0.5 * h * k1v;
    const double k3v = a(v + 0.5 * h * k2v), k3x = v + 0.5 * h * k2v;
    const double k4v = a(v + h * k3v), k4x = v + h * k3v;
    v += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    x += h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
  }
  return {t1, x, v};
}

// Full reverse force from speed v0 to rest: drag helps, the integrands in
// speed are smooth (denominator >= force > 0), so composite Simpson is exact
// to rounding.
Motion brake(double v0, const Axis1D& ax) {
  constexpr int kIntervals = 2000;  // even
  const double h = v0 / kIntervals;
  double t = 0.0, x = 0.0;
  for (int i = 0; i <= kIntervals; ++i) {
    const double v = i * h;
    const double w = (i == 0 || i == kIntervals) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    const double q = ax.force - ax.assist + ax.linear_drag * v + ax.quadratic_drag * v * v;
    t += w * ax.mass / q;
    x += w * ax.mass * v / q;
  }
  return {t * h / 3.0, x * h / 3.0, 0.0};
}

}  // namespace

double minTimeRestToRest(double distance, const Axis1D& ax) {
  if (!(distance > 0.0)) return 0.0;
  if (!(ax.force + ax.assist > 0.0) || !(ax.force - ax.assist > 0.0) || !(ax.mass > 0.0)) {
    return std::numeric_limits<double>::infinity();
  }
  const auto covered = [&](double t1) {
    const Motion m = accelerate(t1, ax);
    return m.distance + brake(m.speed, ax).distance;
  };
  // Bracket the switching time, then bisect on the distance covered.
  double hi = std::sqrt(distance * ax.mass / (ax.force + ax.assist));
  for (int i = 0; i < 200 && covered(hi) < distance; ++i) hi *= 2.0;
  double lo = 0.0;
  for (int i = 0; i < 100 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (covered(mid) < distance ? lo : hi) = mid;
  }
  const Motion m = accelerate(0.5 * (lo + hi), ax);
  return m.time + brake(m.speed, ax).time;
}

}  // namespace holdfast::model
