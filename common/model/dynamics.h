// The 6-DOF model of the paper, (1)-(13), with the corrections of
// ../shared/design/paper-notes.md. Pure functions of their arguments: no
// clocks, no I/O, no state. Templated on the scalar so that the MPC can
// differentiate the same code with ceres::Jet.
#pragma once

#include <cmath>

#include "common/model/types.h"

namespace holdfast::model {

template <typename T>
using Vec3T = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Vec6T = Eigen::Matrix<T, 6, 1>;
template <typename T>
using Mat3T = Eigen::Matrix<T, 3, 3>;
template <typename T>
using StateT = Eigen::Matrix<T, 12, 1>;

// full: eta_dot = blockdiag(R(Theta), T(Theta)) nu, (3) with (5) and (7).
// simplified: the paper's (12), identity for the angular part.
enum class Kinematics { kFull, kSimplified };

struct VehicleParams {
  Vec6 inertia = Vec6::Ones();           // diagonal of M (8), Table 4 (paper E2, E11)
  Vec6 linear_drag = Vec6::Zero();       // (9), magnitudes (paper E1)
  Vec6 quadratic_drag = Vec6::Zero();    // (9)
  double weight_n = 0.0;                 // G, Table 3
  double buoyancy_n = 0.0;               // B, Table 3
  Vec3 cg_m = Vec3::Zero();              // (xg, yg, zg), Table 3
  Vec3 cb_m = Vec3::Zero();              // centre of buoyancy (origin of the body frame)
  bool restoring_forces = true;          // g(eta) on or off (paper E10)
  // The free surface (issue #12): buoyancy scales with the submerged volume
  // of a sphere of this radius about the centre of buoyancy, so a positively
  // buoyant vehicle rises and floats at z ~ 0. 0: always fully submerged
  // (the paper's model; the controller's model keeps it 0).
  double free_surface_radius_m = 0.0;
  Kinematics kinematics = Kinematics::kFull;

  // The paper's "model error": M and D multiplied, weight and buoyancy not
  // (paper-notes.md, "Scenarios, precisely").
  VehicleParams scaled(double mass_scale, double damping_scale) const {
    VehicleParams p = *this;
    p.inertia *= mass_scale;
    p.linear_drag *= damping_scale;
    p.quadratic_drag *= damping_scale;
    return p;
  }
};

// Cross-product matrix: skew(a) b = a x b.
template <typename T>
Mat3T<T> skew(const Vec3T<T>& a) {
  Mat3T<T> s;
  s << T(0), -a(2), a(1), a(2), T(0), -a(0), -a(1), a(0), T(0);
  return s;
}

// The trigonometry of an attitude (phi, theta, psi), computed once where
// several functions of it are evaluated at one point (issue #14: the
// rollout's derivative and Jacobian at each RK4 stage share one). The values
// are the ones each function computed for itself before, so the results are
// the same to the last bit.
template <typename T>
struct Trig {
  T cf, sf, ct, st, cp, sp, tt;
  Trig() = default;
  Trig(const T& phi, const T& theta, const T& psi)
      : cf(cos_(phi)), sf(sin_(phi)), ct(cos_(theta)), st(sin_(theta)), cp(cos_(psi)), sp(sin_(psi)),
        tt(tan_(theta)) {}

 private:
  static T cos_(const T& a) { using std::cos; return cos(a); }
  static T sin_(const T& a) { using std::sin; return sin(a); }
  static T tan_(const T& a) { using std::tan; return tan(a); }
};

// Body-to-inertial rotation, zyx convention: R = Rz(psi) Ry(theta) Rx(phi).
// The printed R1 (5) has typos (paper R1) and so does K(eta2) in (12)
// (docs/paper-errata.md E14); this is the standard form.
template <typename T>
Mat3T<T> rotation(const Trig<T>& a) {
  const T &cf = a.cf, &sf = a.sf, &ct = a.ct, &st = a.st, &cp = a.cp, &sp = a.sp;
  Mat3T<T> r;
  r << cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st,  //
      sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf,   //
      -st, ct * sf, ct * cf;
  return r;
}
template <typename T>
Mat3T<T> rotation(const T& phi, const T& theta, const T& psi) {
  return rotation(Trig<T>(phi, theta, psi));
}

// Euler-angle rate matrix T(Theta) of (7); singular at theta = +-pi/2.
template <typename T>
Mat3T<T> eulerRate(const Trig<T>& a) {
  const T &cf = a.cf, &sf = a.sf, &ct = a.ct, &tt = a.tt;
  Mat3T<T> t;
  t << T(1), sf * tt, cf * tt,  //
      T(0), cf, -sf,            //
      T(0), sf / ct, cf / ct;
  return t;
}
template <typename T>
Mat3T<T> eulerRate(const T& phi, const T& theta) {
  return eulerRate(Trig<T>(phi, theta, T(0)));
}

// eta_dot = J(eta) nu.
template <typename T>
Vec6T<T> etaDot(Kinematics kinematics, const Trig<T>& a, const Vec6T<T>& nu) {
  Vec6T<T> d;
  d.template head<3>() = rotation(a) * nu.template head<3>();
  if (kinematics == Kinematics::kFull) {
    d.template tail<3>() = eulerRate(a) * nu.template tail<3>();
  } else {
    d.template tail<3>() = nu.template tail<3>();  // (12)
  }
  return d;
}
template <typename T>
Vec6T<T> etaDot(Kinematics kinematics, const Vec6T<T>& eta, const Vec6T<T>& nu) {
  return etaDot(kinematics, Trig<T>(eta(3), eta(4), eta(5)), nu);
}

// C(V) V with C(V) = [[0, -S(M1 V1)], [-S(M1 V1), -S(M2 V2)]] (paper E3):
// skew-symmetric, so V^T C(V) V = 0 and C does no work.
template <typename T>
Vec6T<T> coriolisForce(const VehicleParams& p, const Vec6T<T>& nu) {
  const Vec3T<T> v1 = nu.template head<3>();
  const Vec3T<T> v2 = nu.template tail<3>();
  const Vec3T<T> m1v1(T(p.inertia(0)) * v1(0), T(p.inertia(1)) * v1(1),
                      T(p.inertia(2)) * v1(2));
  const Vec3T<T> m2v2(T(p.inertia(3)) * v2(0), T(p.inertia(4)) * v2(1),
                      T(p.inertia(5)) * v2(2));
  Vec6T<T> c;
  c.template head<3>() = -m1v1.cross(v2);
  c.template tail<3>() = -m1v1.cross(v1) - m2v2.cross(v2);
  return c;
}

// D(V) V with D(V) = diag(d_lin + d_quad |V|) (9), coefficients >= 0 (paper E1).
template <typename T>
Vec6T<T> dampingForce(const VehicleParams& p, const Vec6T<T>& nu) {
  using std::abs;
  Vec6T<T> d;
  for (int i = 0; i < 6; ++i) {
    d(i) = (T(p.linear_drag(i)) + T(p.quadratic_drag(i)) * abs(nu(i))) * nu(i);
  }
  return d;
}

// The submerged fraction of a sphere of radius r whose centre is at depth z
// (NED, z down): 1 below z = r, 0 above z = -r, the spherical cap between.
template <typename T>
T submergedFraction(const T& z, double r) {
  T h = z + T(r);  // submerged height from the sphere's bottom
  if (h <= T(0)) return T(0);
  if (h >= T(2 * r)) return T(1);
  return h * h * (T(3 * r) - h) / T(4 * r * r * r);
}

// Restoring forces g(eta), Fossen (2011) eq. (4.6) (paper E10). The paper sets
// g = 0; restoring_forces = false reproduces that.
template <typename T>
Vec6T<T> restoringForce(const VehicleParams& p, const Vec6T<T>& eta, const Trig<T>& a) {
  Vec6T<T> g = Vec6T<T>::Zero();
  if (!p.restoring_forces) return g;
  const T &sf = a.sf, &cf = a.cf, &st = a.st, &ct = a.ct;
  const double w = p.weight_n;
  T b = T(p.buoyancy_n);
  if (p.free_surface_radius_m > 0.0) b = b * submergedFraction(eta(2), p.free_surface_radius_m);
  const T xs = T(p.cg_m(0) * w) - T(p.cb_m(0)) * b;
  const T ys = T(p.cg_m(1) * w) - T(p.cb_m(1)) * b;
  const T zs = T(p.cg_m(2) * w) - T(p.cb_m(2)) * b;
  g(0) = (T(w) - b) * st;
  g(1) = -(T(w) - b) * ct * sf;
  g(2) = -(T(w) - b) * ct * cf;
  g(3) = -ys * ct * cf + zs * ct * sf;
  g(4) = zs * st + xs * ct * cf;
  g(5) = -xs * ct * sf - ys * st;
  return g;
}
template <typename T>
Vec6T<T> restoringForce(const VehicleParams& p, const Vec6T<T>& eta) {
  return restoringForce(p, eta, Trig<T>(eta(3), eta(4), eta(5)));
}

// A force and moment given in the inertial frame (a current pushing the
// vehicle, paper-notes "Scenarios") expressed in the body frame.
template <typename T>
Vec6T<T> inertialToBody(const Vec6T<T>& eta, const Vec6T<T>& tau_inertial) {
  const Mat3T<T> rt = rotation(eta(3), eta(4), eta(5)).transpose();
  Vec6T<T> b;
  b.template head<3>() = rt * tau_inertial.template head<3>();
  b.template tail<3>() = rt * tau_inertial.template tail<3>();
  return b;
}

// f of (13): lambda_dot for a total body-frame generalised force tau_body
// (thrust S u plus disturbance), M V_dot = tau - C(V)V - D(V)V - g(eta).
template <typename T>
StateT<T> derivative(const VehicleParams& p, const StateT<T>& x, const Vec6T<T>& tau_body, const Trig<T>& a) {
  const Vec6T<T> eta = x.template head<6>();
  const Vec6T<T> nu = x.template tail<6>();
  const Vec6T<T> rhs =
      tau_body - coriolisForce(p, nu) - dampingForce(p, nu) - restoringForce(p, eta, a);
  StateT<T> xd;
  xd.template head<6>() = etaDot(p.kinematics, a, nu);
  for (int i = 0; i < 6; ++i) xd(6 + i) = rhs(i) / T(p.inertia(i));
  return xd;
}
template <typename T>
StateT<T> derivative(const VehicleParams& p, const StateT<T>& x, const Vec6T<T>& tau_body) {
  return derivative(p, x, tau_body, Trig<T>(x(3), x(4), x(5)));
}

// Matrix forms, for tests and analysis (the hot paths use the vector forms).
Mat6 inertiaMatrix(const VehicleParams& p);
Mat6 coriolisMatrix(const VehicleParams& p, const Vec6& nu);
Mat6 dampingMatrix(const VehicleParams& p, const Vec6& nu);
// 1/2 V^T M V.
double kineticEnergy(const VehicleParams& p, const Vec6& nu);
// Largest |g_i(eta)| over all attitudes, per axis (for Assumption 2, (30)).
Vec6 restoringBound(const VehicleParams& p);
// Wraps an angle to (-pi, pi].
double wrapAngle(double a);
// eta - eta_d with the three angles wrapped to (-pi, pi].
Vec6 poseError(const Vec6& eta, const Vec6& eta_d);

}  // namespace holdfast::model
