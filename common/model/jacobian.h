// Analytic derivatives of the model (13) and of one RK4 step with
// zero-order-hold thrust: what the MPC's rollout needs (forward sensitivities
// dx_k/du_j). Checked against automatic differentiation in the tests.
#pragma once

#include "common/model/dynamics.h"

namespace holdfast::model {

using Mat12 = Eigen::Matrix<double, 12, 12>;
using Mat12xN = Eigen::Matrix<double, 12, Eigen::Dynamic, 0, 12, kMaxThrusters>;

// df/dx at (x, tau_body) with tau_body held constant (the MPC holds the
// disturbance estimate constant in the body frame over its short horizon).
Mat12 stateJacobian(const VehicleParams& p, const State& x);

// One RK4 step of x_dot = f(x, S u + tau_body) over h, with
// phi = dx+/dx and gamma = dx+/du (either may be null).
State rk4StepWithJacobians(const VehicleParams& p, const AllocMatrix& s, const State& x,
                           const ThrustVec& u, const Vec6& tau_body, double h, Mat12* phi,
                           Mat12xN* gamma);

}  // namespace holdfast::model
