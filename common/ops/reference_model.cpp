#include "common/ops/reference_model.h"

#include <algorithm>
#include <cmath>

#include "common/model/dynamics.h"

namespace holdfast::ops {

ReferenceModel::ReferenceModel(const ReferenceLimits& limits, double dt) : limits_(limits), dt_(dt) {
  // Explicit integration of w^3 needs w h well below 1: 1 ms substeps.
  substeps_ = std::max(1, static_cast<int>(std::ceil(dt / 1e-3 - 1e-9)));
}

void ReferenceModel::reset(const model::Vec6& eta) {
  r_ = eta;
  v_.setZero();
  a_.setZero();
}

void ReferenceModel::advance(State* s, const model::Vec6& target) const {
  const double h = dt_ / substeps_;
  for (int q = 0; q < substeps_; ++q) {
    for (int i = 0; i < 6; ++i) {
      const double w = limits_.natural_frequency(i), vmax = limits_.max_speed(i), amax = limits_.max_accel(i);
      double e = target(i) - s->r(i);
      if (i >= 3) e = model::wrapAngle(e);
      const double c = 3.0;  // 2 zeta + 1, zeta = 1
      const double jerk = w * w * w * e - c * w * w * s->v(i) - c * w * s->a(i);
      double a = std::clamp(s->a(i) + h * jerk, -amax, amax);
      double v = s->v(i) + h * a;
      // Speed limit, and the speed from which the acceleration limit still
      // stops at the target.
      const double vstop = std::sqrt(2.0 * amax * std::abs(e));
      const double lim = std::min(vmax, vstop);
      if (std::abs(v) > lim && v * e >= 0.0) {
        // Brake along the stopping curve, never harder than the limit.
        v = std::clamp(std::copysign(lim, v), s->v(i) - amax * h, s->v(i) + amax * h);
        a = (v - s->v(i)) / h;
      } else if (std::abs(v) > vmax) {
        v = std::copysign(vmax, v);
      }
      s->a(i) = a;
      s->v(i) = v;
      s->r(i) += h * v;
      if (i >= 3) s->r(i) = model::wrapAngle(s->r(i));
    }
  }
}

const model::Vec6& ReferenceModel::step(const model::Vec6& target) {
  if (!limits_.enabled) {
    r_ = target;
    v_.setZero();
    a_.setZero();
    return r_;
  }
  State s{r_, v_, a_};
  advance(&s, target);
  r_ = s.r;
  v_ = s.v;
  a_ = s.a;
  return r_;
}

void ReferenceModel::preview(const model::Vec6& target, int stages, std::vector<model::Vec6>* out) const {
  out->resize(static_cast<size_t>(std::max(0, stages)));
  State s{r_, v_, a_};
  for (int k = 0; k < stages; ++k) {
    (*out)[static_cast<size_t>(k)] = limits_.enabled ? s.r : target;
    if (limits_.enabled) advance(&s, target);
  }
}

}  // namespace holdfast::ops
