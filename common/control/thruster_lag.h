// The thrusters' first-order lag (time constant tau) as the controller and the
// MPC model it over one control period mu, with the command u held over the
// period from thrust T at its start:
//   T_end = beta T + (1 - beta) u,            beta = exp(-mu / tau),
//   mean thrust over the period = alpha T + (1 - alpha) u,
//                                             alpha = tau / mu (1 - beta).
// One definition for every place that needs it: the controller's estimate of
// the thrust now, the MPC's plan (mpc.cpp's lag_a / lag_c, mpc_riccati.cpp's
// augmented state), replay's reconstruction of that estimate, and the
// benchmarks' inputs. The same expressions as each place wrote before, so
// the same values to the bit.
#pragma once

#include <cmath>

#include "common/model/types.h"

namespace holdfast::control {

struct ThrusterLag {
  double beta = 0.0;
  double alpha = 0.0;

  // tau > 0 and mu > 0 (the callers test tau > 0: no lag modelled otherwise).
  static ThrusterLag over(double mu, double tau) {
    ThrusterLag l;
    l.beta = std::exp(-mu / tau);
    l.alpha = tau / mu * (1.0 - l.beta);
    return l;
  }
  // The thrust at the period's end.
  model::ThrustVec next(const model::ThrustVec& thrust, const model::ThrustVec& command) const {
    return beta * thrust + (1.0 - beta) * command;
  }
};

}  // namespace holdfast::control
