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
      // The speed wanted here: the limit, the speed from which 60 % of the
      // acceleration limit still stops at the target (the rest is for the
      // jerk limit's lag), and w |e| near it.
      const double want = std::copysign(std::min({vmax, std::sqrt(2.0 * 0.6 * amax * std::abs(e)), w * std::abs(e)}), e);
      // A critically damped velocity loop (poles at -2w with the w |e| tail)...
      const double a_want = std::clamp(4.0 * w * (want - s->v(i)), -amax, amax);
      // ...whose acceleration moves at most 4 amax w per second (the jerk
      // limit). Tuned on 0.02-100 m moves and w 0.3-2 rad/s: no overshoot.
      const double jmax = 4.0 * amax * w;
      s->a(i) += std::clamp(a_want - s->a(i), -jmax * h, jmax * h);
      s->v(i) = std::clamp(s->v(i) + h * s->a(i), -vmax, vmax);
      s->r(i) += h * s->v(i);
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
