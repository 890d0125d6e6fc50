// Fixed-size linear-algebra types shared by the model and the controllers.
// Thrust vectors and allocation matrices have a dynamic column count bounded
// by kMaxThrusters, so they live on the stack: the control step never
// allocates.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace holdfast::model {

inline constexpr int kMaxThrusters = 16;

using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
// lambda = (eta, nu): eta = (x, y, z, phi, theta, psi) inertial NED,
// nu = (u, v, w, p, q, r) body frame (the paper's V).
using State = Eigen::Matrix<double, 12, 1>;

using ThrustVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxThrusters, 1>;
using AllocMatrix = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxThrusters>;
using PinvMatrix = Eigen::Matrix<double, Eigen::Dynamic, 6, 0, kMaxThrusters, 6>;

inline Vec6 etaOf(const State& x) { return x.head<6>(); }
inline Vec6 nuOf(const State& x) { return x.tail<6>(); }

}  // namespace holdfast::model
