#include "common/model/dynamics.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace holdfast::model {

Mat6 inertiaMatrix(const VehicleParams& p) { return p.inertia.asDiagonal(); }

Mat6 coriolisMatrix(const VehicleParams& p, const Vec6& nu) {
  const Vec3 m1v1 = p.inertia.head<3>().cwiseProduct(nu.head<3>());
  const Vec3 m2v2 = p.inertia.tail<3>().cwiseProduct(nu.tail<3>());
  Mat6 c = Mat6::Zero();
  c.block<3, 3>(0, 3) = -skew<double>(m1v1);  // paper E3
  c.block<3, 3>(3, 0) = -skew<double>(m1v1);
  c.block<3, 3>(3, 3) = -skew<double>(m2v2);
  return c;
}

Mat6 dampingMatrix(const VehicleParams& p, const Vec6& nu) {
  return (p.linear_drag + p.quadratic_drag.cwiseProduct(nu.cwiseAbs())).asDiagonal();
}

double kineticEnergy(const VehicleParams& p, const Vec6& nu) {
  return 0.5 * nu.dot(p.inertia.cwiseProduct(nu));
}

Vec6 restoringBound(const VehicleParams& p) {
  Vec6 b = Vec6::Zero();
  if (!p.restoring_forces) return b;
  const double w = p.weight_n, bu = p.buoyancy_n;
  const double xs = p.cg_m(0) * w - p.cb_m(0) * bu;
  const double ys = p.cg_m(1) * w - p.cb_m(1) * bu;
  const double zs = p.cg_m(2) * w - p.cb_m(2) * bu;
  b.head<3>().setConstant(std::abs(w - bu));
  // Not std::hypot: glibc's differs in the last bit between x86-64 and
  // aarch64 (deploy/debian/arm64-compare.py), and these moments are far from
  // overflow.
  auto norm2 = [](double a, double c) { return std::sqrt(a * a + c * c); };
  b(3) = norm2(ys, zs);  // max over phi of |-ys c(phi) + zs s(phi)| at theta = 0
  b(4) = norm2(zs, xs);
  b(5) = norm2(xs, ys);
  return b;
}

double wrapAngle(double a) {
  constexpr double kPi = std::numbers::pi;
  double r = std::fmod(a + kPi, 2.0 * kPi);
  if (r < 0.0) r += 2.0 * kPi;
  r -= kPi;  // [-pi, pi)
  return r == -kPi ? kPi : r;
}

Vec6 poseError(const Vec6& eta, const Vec6& eta_d) {
  Vec6 e = eta - eta_d;
  for (int i = 3; i < 6; ++i) e(i) = wrapAngle(e(i));
  return e;
}

}  // namespace holdfast::model
