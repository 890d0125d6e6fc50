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

// The four points at which one RK4 step evaluates f, with their
// trigonometry: all its Jacobians need of it. rk4Step records them, and
// rk4Jacobians turns a record into phi and gamma later, so that a rollout
// whose plan is then accepted is not computed again to linearise it
// (issue #14). rk4Step + rk4Jacobians = rk4StepWithJacobians, to the bit.
struct Rk4Stages {
  State x[4];
  Trig<double> a[4];
};
State rk4Step(const VehicleParams& p, const AllocMatrix& s, const State& x, const ThrustVec& u,
              const Vec6& tau_body, double h, Rk4Stages* stages);
void rk4Jacobians(const VehicleParams& p, const AllocMatrix& s, const Rk4Stages& stages, double h,
                  Mat12* phi, Mat12xN* gamma);

}  // namespace holdfast::model
