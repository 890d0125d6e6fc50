#include "common/model/jacobian.h"

#include <cmath>

#include "common/util/fixed_products.h"
#include "common/util/vector_clones.h"

namespace holdfast::model {

namespace {

// dR/dphi, dR/dtheta, dR/dpsi of R = Rz(psi) Ry(theta) Rx(phi), closed form.
void dRotation(double cf, double sf, double ct, double st, double cp, double sp, Mat3* dphi, Mat3* dtheta,
               Mat3* dpsi) {
  *dphi << 0, sp * sf + cp * st * cf, sp * cf - cp * sf * st,  //
      0, -cp * sf + st * sp * cf, -cp * cf - st * sp * sf,     //
      0, ct * cf, -ct * sf;
  *dtheta << -cp * st, cp * ct * sf, cp * cf * ct,  //
      -sp * st, sf * ct * sp, ct * sp * cf,         //
      -ct, -st * sf, -st * cf;
  *dpsi << -sp * ct, -cp * cf - sp * st * sf, cp * sf - sp * cf * st,  //
      cp * ct, -sp * cf + sf * st * cp, sp * sf + st * cp * cf,        //
      0, 0, 0;
}

using Mat12x9 = Eigen::Matrix<double, 12, 9>;

// df/dx at x, whose attitude's trigonometry is `a`, less its first three
// columns (the position's), which are zero: nothing in f depends on the
// position. rk4Jacobians and the Riccati sweeps rely on that; the finite
// differences of tests/model/jacobian_test.cpp check every column. Column c
// here is df/dx's column 3 + c: RK4's products need only these, built here
// in place rather than copied out of the 12 x 12 (issue #14).
Mat12x9 movingJacobian(const VehicleParams& p, const State& x, const Trig<double>& a) {
  const Vec3 v1 = x.segment<3>(6), v2 = x.segment<3>(9);
  Mat12x9 j = Mat12x9::Zero();

  // Kinematics: d(R v1)/dTheta and R; d(T v2)/dTheta and T.
  Mat3 dphi, dtheta, dpsi;
  dRotation(a.cf, a.sf, a.ct, a.st, a.cp, a.sp, &dphi, &dtheta, &dpsi);
  j.block<3, 1>(0, 0) = dphi * v1;
  j.block<3, 1>(0, 1) = dtheta * v1;
  j.block<3, 1>(0, 2) = dpsi * v1;
  j.block<3, 3>(0, 3) = rotation(a);
  if (p.kinematics == Kinematics::kFull) {
    const double sf = a.sf, cf = a.cf, ct = a.ct, tt = a.tt;
    const double sec2 = 1.0 / (ct * ct);
    Mat3 dtf, dtt;
    dtf << 0, cf * tt, -sf * tt,  //
        0, -sf, -cf,              //
        0, cf / ct, -sf / ct;
    dtt << 0, sf * sec2, cf * sec2,  //
        0, 0, 0,                     //
        0, sf * tt / ct, cf * tt / ct;
    j.block<3, 1>(3, 0) = dtf * v2;
    j.block<3, 1>(3, 1) = dtt * v2;
    j.block<3, 3>(3, 6) = eulerRate(a);
  } else {
    j.block<3, 3>(3, 6) = Mat3::Identity();
  }

  // Dynamics: nu_dot = M^-1 (tau - C(nu) nu - D(nu) nu - g(eta)).
  Eigen::Matrix<double, 6, 9> dn = Eigen::Matrix<double, 6, 9>::Zero();
  if (p.restoring_forces) {
    const double sf = a.sf, cf = a.cf, st = a.st, ct = a.ct;
    const double w = p.weight_n, b = p.buoyancy_n, wb = w - b;
    const double xs = p.cg_m(0) * w - p.cb_m(0) * b;
    const double ys = p.cg_m(1) * w - p.cb_m(1) * b;
    const double zs = p.cg_m(2) * w - p.cb_m(2) * b;
    Eigen::Matrix<double, 6, 2> dg;  // columns: d/dphi, d/dtheta
    dg << 0, wb * ct,                                    //
        -wb * ct * cf, wb * st * sf,                     //
        wb * ct * sf, wb * st * cf,                      //
        ys * ct * sf + zs * ct * cf, ys * st * cf - zs * st * sf,  //
        -xs * ct * sf, zs * ct - xs * st * cf,           //
        -xs * ct * cf, xs * st * sf - ys * ct;
    dn.block<6, 2>(0, 0) = -dg;
  }
  const Vec3 m1v1 = p.inertia.head<3>().cwiseProduct(v1);
  const Vec3 m2v2 = p.inertia.tail<3>().cwiseProduct(v2);
  const Mat3 m1 = p.inertia.head<3>().asDiagonal();
  const Mat3 m2 = p.inertia.tail<3>().asDiagonal();
  // -C(nu) nu = [(M1 v1) x v2; (M1 v1) x v1 + (M2 v2) x v2] (paper E3)
  Mat6 dc;
  dc.block<3, 3>(0, 0) = -skew<double>(v2) * m1;
  dc.block<3, 3>(0, 3) = skew<double>(m1v1);
  dc.block<3, 3>(3, 0) = skew<double>(m1v1) - skew<double>(v1) * m1;
  dc.block<3, 3>(3, 3) = skew<double>(m2v2) - skew<double>(v2) * m2;
  dn.block<6, 6>(0, 3) = dc;
  for (int i = 0; i < 6; ++i) {
    dn(i, 3 + i) -= p.linear_drag(i) + 2.0 * p.quadratic_drag(i) * std::abs(x(6 + i));
  }
  for (int i = 0; i < 6; ++i) j.row(6 + i) = dn.row(i) / p.inertia(i);
  return j;
}

Trig<double> trigOf(const State& x) { return Trig<double>(x(3), x(4), x(5)); }

}  // namespace

Mat12 stateJacobian(const VehicleParams& p, const State& x) {
  Mat12 j;
  j.leftCols<3>().setZero();
  j.rightCols<9>() = movingJacobian(p, x, trigOf(x));
  return j;
}

HOLDFAST_VECTOR_CLONES State rk4Step(const VehicleParams& p, const AllocMatrix& s, const State& x,
                                     const ThrustVec& u, const Vec6& tau_body, double h, Rk4Stages* st) {
  const Vec6 tau = s * u + tau_body;
  // Each stage's trigonometry once, for its derivative and its Jacobian.
  st->x[0] = x;
  st->a[0] = trigOf(x);
  const State k1 = derivative<double>(p, x, tau, st->a[0]);
  st->x[1] = x + 0.5 * h * k1;
  st->a[1] = trigOf(st->x[1]);
  const State k2 = derivative<double>(p, st->x[1], tau, st->a[1]);
  st->x[2] = x + 0.5 * h * k2;
  st->a[2] = trigOf(st->x[2]);
  const State k3 = derivative<double>(p, st->x[2], tau, st->a[2]);
  st->x[3] = x + h * k3;
  st->a[3] = trigOf(st->x[3]);
  const State k4 = derivative<double>(p, st->x[3], tau, st->a[3]);
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

HOLDFAST_VECTOR_CLONES State rk4StepWithJacobians(const VehicleParams& p, const AllocMatrix& s, const State& x,
                                                  const ThrustVec& u, const Vec6& tau_body, double h, Mat12* phi,
                                                  Mat12xN* gamma) {
  Rk4Stages st;
  const State next = rk4Step(p, s, x, u, tau_body, h, &st);
  if (phi != nullptr || gamma != nullptr) rk4Jacobians(p, s, st, h, phi, gamma);
  return next;
}

HOLDFAST_VECTOR_CLONES void rk4Jacobians(const VehicleParams& p, const AllocMatrix& s, const Rk4Stages& st,
                                         double h, Mat12* phi, Mat12xN* gamma) {
  // The position does not enter f (the model is invariant under translation):
  // df/dx's first three columns are zero, so are those of every kix below,
  // and phi's are the identity's. The products run over the other nine
  // columns only, and f M = f.rightCols<9>() M.bottomRows<9>() for any M:
  // 12 x 9 x 9 instead of 12 x 12 x 12 (issue #14). g_i = f_i.rightCols<9>().
  const Mat12x9 g1 = movingJacobian(p, st.x[0], st.a[0]), g2 = movingJacobian(p, st.x[1], st.a[1]),
                g3 = movingJacobian(p, st.x[2], st.a[2]), g4 = movingJacobian(p, st.x[3], st.a[3]);
  using Mat9 = Eigen::Matrix<double, 9, 9>;
  using Vec9 = Eigen::Matrix<double, 9, 1>;
  // The products g m: g.lazyProduct(m)'s values (coefficient-wise
  // fixed-size products; Eigen's default here is its blocked product, three
  // times slower), as loops over the rows that vectorise (util::combine,
  // the same bits; issue #14).
  const auto times = [](const Mat12x9& g, const Mat9& m) {
    Mat12x9 out;
    for (int j = 0; j < 9; ++j) util::combine<9, 12>(g.data(), m.col(j).data(), 0, 12, out.col(j).data());
    return out;
  };
  const auto timesVec = [](const Mat12x9& g, const Vec9& v) {
    State out;
    util::combine<9, 12>(g.data(), v.data(), 0, 12, out.data());
    return out;
  };
  if (phi != nullptr) {
    const Mat9 i9 = Mat9::Identity();
    const Mat12x9& k1x = g1;
    const Mat12x9 k2x = times(g2, Mat9(i9 + 0.5 * h * k1x.bottomRows<9>()));
    const Mat12x9 k3x = times(g3, Mat9(i9 + 0.5 * h * k2x.bottomRows<9>()));
    const Mat12x9 k4x = times(g4, Mat9(i9 + h * k3x.bottomRows<9>()));
    phi->setIdentity();
    phi->rightCols<9>() += (h / 6.0) * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
  }
  if (gamma != nullptr) {
    // df/du = [0; M^-1 S], the same at every stage. Column by column: fixed
    // small products, much cheaper than a dynamic-size matrix product; the
    // kinematic half of df/du is zero.
    gamma->resize(12, s.cols());
    for (Eigen::Index c = 0; c < s.cols(); ++c) {
      Vec6 gv;
      for (int i = 0; i < 6; ++i) gv(i) = s(i, c) / p.inertia(i);
      State g = State::Zero();
      g.tail<6>() = gv;
      const Vec6 hgv = 0.5 * h * gv;
      State g2u;  // g2.rightCols<6>().lazyProduct(hgv): its columns 3..8
      util::combine<6, 12>(g2.data() + 3 * 12, hgv.data(), 0, 12, g2u.data());
      const State k2u = g2u + g;
      const State k3u = timesVec(g3, Vec9(0.5 * h * k2u.tail<9>())) + g;
      const State k4u = timesVec(g4, Vec9(h * k3u.tail<9>())) + g;
      gamma->col(c) = (h / 6.0) * (g + 2.0 * k2u + 2.0 * k3u + k4u);
    }
  }
}

}  // namespace holdfast::model
