// Gains of the PID secondary law (19)-(20).
#pragma once

#include "common/model/types.h"

namespace holdfast::control {

using model::Vec6;

struct PidGains {
  Vec6 kp = Vec6::Zero();
  Vec6 kd = Vec6::Zero();
  Vec6 ki = Vec6::Zero();
};

// Per-axis inertia-scaled gains (paper E6): Kp = M w^2, Kd = 2 zeta w M,
// Ki = kappa M. The paper's Kp = Kd = Ki = 8 on every axis gives Kd/Mr ~ 515 1/s
// in yaw, far beyond what 50 Hz sampling can hold.
inline PidGains scaledGains(const Vec6& inertia, const Vec6& omega, const Vec6& zeta,
                            const Vec6& kappa) {
  PidGains g;
  g.kp = inertia.cwiseProduct(omega.cwiseProduct(omega));
  g.kd = 2.0 * inertia.cwiseProduct(zeta.cwiseProduct(omega));
  g.ki = inertia.cwiseProduct(kappa);
  return g;
}

}  // namespace holdfast::control
