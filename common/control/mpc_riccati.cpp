// The receding-horizon problem's Levenberg-Marquardt step by a Riccati
// recursion (issue #14): the same iteration as ceres::TinySolver (Jacobi
// scaling from the first Jacobian, the diagonal damping u clamp(diag J^T J),
// the gain ratio and its update of u, the same three stopping tests), but the
// step (J^T J + Lambda) dx = -J^T r is solved over the stages instead of as
// one dense system.
//
// Single shooting's Jacobian is dense (every later state depends on every
// earlier move), so TinySolver's J^T J costs O((N n)^2 N) per iteration. The
// same step is the minimiser of a linear-quadratic problem over the stages:
//   min sum_m |r_m + D E dz_m|^2 + |r_T + G dx_N|^2
//       + sum_k |r_k^s + J_k^s du_k|^2 + du_k^T Lambda_k du_k
//   s.t. dz_{k+1} = A_k dz_k + B_k du_k,  dz_0 = 0,
// with A_k = Phi_k, B_k = Gamma_k (the rollout's sensitivities), or, with the
// thruster lag, the state z = (x, T) augmented by the thrusters' response:
// T_{k+1} = beta T_k + (1 - beta) u_k, thrust over the stage
// v_k = alpha T_k + (1 - alpha) u_k (the lag_a / lag_c of mpc.cpp in
// recursive form). The stage terms (effort, box, (18) on u_0) are the same
// ceres::CostFunction blocks TinySolver evaluates. A backward Riccati sweep
// and a forward one solve it in O(N (nz^3 + n^3)); the diagonal of J^T J and
// the gradient J^T r, which TinySolver reads off the dense matrices, come
// from two backward sweeps of the same cost.
//
// No clocks, no I/O, no allocation per solve (scratch sized once).
#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "common/control/mpc.h"
#include "common/control/mpc_shared.h"
#include "common/util/fixed_products.h"
#include "common/util/vector_clones.h"

namespace holdfast::control {

namespace {

using util::combine;

// The sweeps over the stages, at compile-time sizes where they are known:
// nz = 12 (no lag) or 18 (six thrusters with the lag), n = 6; otherwise
// dynamic sizes. Fixed sizes let the small products be unrolled (lazyProduct:
// coefficient-wise, no packing), three times faster than Eigen's blocked
// product at 12 x 12 here.
template <int NZ, int NU>
struct Sweeps {
  static constexpr int MZ = NZ == Eigen::Dynamic ? kMaxZ : NZ;
  static constexpr int MU = NU == Eigen::Dynamic ? model::kMaxThrusters : NU;
  using TZ = Eigen::Matrix<double, NZ, NZ, 0, MZ, MZ>;
  using TZU = Eigen::Matrix<double, NZ, NU, 0, MZ, MU>;
  using TUZ = Eigen::Matrix<double, NU, NZ, 0, MU, MZ>;
  using TU = Eigen::Matrix<double, NU, NU, 0, MU, MU>;
  using VZ = Eigen::Matrix<double, NZ, 1, 0, MZ, 1>;
  using VU = Eigen::Matrix<double, NU, 1, 0, MU, 1>;
  // nz and n: the compile-time sizes where they are fixed, so that the loops
  // over them have constant bounds (unrolled; the same operations).
  static int zs(const Mpc::Riccati& q) {
    if constexpr (NZ != Eigen::Dynamic) {
      return NZ;
    } else {
      return q.nz;
    }
  }
  static int us(const Mpc::Riccati& q) {
    if constexpr (NU != Eigen::Dynamic) {
      return NU;
    } else {
      return q.n;
    }
  }
  // Stage k's a and b where the linearisation stored them, viewed at this
  // size rather than copied (a copy of 18 x 18 per stage and sweep: issue
  // #14). The same values, read in place.
  using AZ = Eigen::Map<const TZ>;
  using BZ = Eigen::Map<const TZU>;
  static AZ stageA(const Mpc::Riccati& q, size_t k) { return AZ(q.a[k].data(), zs(q), zs(q)); }
  static BZ stageB(const Mpc::Riccati& q, size_t k) { return BZ(q.b[k].data(), zs(q), us(q)); }
  // a's first 12 rows transposed (nz x 12, column-major): at[k nz + j] = a(k, j).
  static const double* stageAT(const Mpc::Riccati& q, size_t k) { return q.at[k].data(); }
  // At the fixed sizes the products below run as combine()'s loops over
  // contiguous entries, which vectorise: the same values as the Eigen
  // expressions the dynamic sizes still use, bit for bit (common/util/fixed_products.h).
  static constexpr bool kFixed = NZ != Eigen::Dynamic && NU != Eigen::Dynamic;

  // The state cost at z_N: D^2 on x plus G^T G, and its linear term.
  static void terminal(const Mpc::Shared& s, const Mpc::Riccati& q, const Eigen::VectorXd& res, TZ* w, VZ* mu) {
    w->setZero(zs(q), zs(q));
    mu->setZero(zs(q));
    if constexpr (kFixed) {  // G^T G by columns over G transposed, as the lazy product gives it
      const model::Mat12 gt = s.terminal_g.transpose();
      for (int j = 0; j < 12; ++j) combine<12, 12>(gt.data(), s.terminal_g.col(j).data(), 0, 12, w->col(j).data());
    } else {
      w->template topLeftCorner<12, 12>() = s.terminal_g.transpose().lazyProduct(s.terminal_g);
    }
    mu->template head<12>() = s.terminal_g.transpose() * res.segment<12>(12 * q.nh);
    addStage(s, q.nh, res, w, mu);
  }
  // Adds the state cost of z_m (m = 1..N): D^2 on x, D r_m.
  static void addStage(const Mpc::Shared& s, int m, const Eigen::VectorXd& res, TZ* w, VZ* mu) {
    for (int i = 0; i < 12; ++i) {
      (*w)(i, i) += s.sqrt_q(i) * s.sqrt_q(i);
      (*mu)(i) += s.sqrt_q(i) * res(12 * (m - 1) + i);
    }
  }

  // diag(J^T J) and J^T r per parameter: backward sweeps of the state cost
  // W_m = Q_m + A_m^T W_{m+1} A_m and mu_m = q_m + A_m^T mu_{m+1}.
  static void gramian(const Mpc::Shared& s, Mpc::Riccati* qp, const Eigen::VectorXd& res) {
    Mpc::Riccati& q = *qp;
    const int n = us(q);
    TZ w;
    VZ mu;
    terminal(s, q, res, &w, &mu);
    q.w_end = w;  // for the step's sweeps at this linearisation (the same terms)
    q.mu_end = mu;
    for (int k = q.nh - 1; k >= 0; --k) {
      const size_t sk = static_cast<size_t>(k);
      const bool last = k == q.nh - 1;
      const BZ b = stageB(q, sk);
      const TZU wb = timesB(q, w, b);
      const VU g = bTv(q, b, mu) + q.gs[sk];
      for (int i = 0; i < n; ++i) {
        q.diag(k * n + i) = bTm(q, b, wb, i, i) + q.r0[sk](i, i);
        q.grad(k * n + i) = g(i);
      }
      const AZ a = stageA(q, sk);
      if (last) {
        // Every step's sweep at this linearisation starts with these
        // products of P_N = W_N.
        TU h;
        TUZ f;
        VU gl;
        undampedStageModel(q, k, a, b, wb, mu, &h, &f, &gl, true);  // for step() only
        q.h_last = h;
        q.f_last = f;
        q.g_last = gl;
      }
      if (k == 0) break;
      const double* at = stageAT(q, sk);
      const TZ wa = timesA(q, w, a);
      mu = aTv(q, a, at, mu);
      // W symmetric: the lower triangle, mirrored.
      if constexpr (kFixed) {
        TZ full;
        for (int j = 0; j < NZ; ++j) aTmColumn(q, at, wa, j, full.col(j).data());
        lowerMirrored(full, &w);
      } else {
        for (int j = 0; j < zs(q); ++j) {
          for (int i = j; i < zs(q); ++i) w(i, j) = w(j, i) = aTm(q, a, wa, i, j);
        }
      }
      if (last) {  // and costToGo's A^T P A, A^T pv
        q.ata_last = w;
        q.atpv_last = mu;
      }
      addStage(s, k, res, &w, &mu);
    }
  }

  // p a and b^T a for a stage matrix a whose first q.unit columns are unit
  // vectors (the position's: the model is invariant under translation, so
  // x_{k+1} depends on the position as the identity does): those columns
  // are copies, the products run over the others (issue #14).
  //
  // With the thrusters' lag (nz = 12 + n, z = (x, T)) every a and b has the
  // same zeros: a = [Phi, alpha Gamma; 0, beta I], b = [(1 - alpha) Gamma;
  // (1 - beta) I] (the lag's rows are diagonal). The products skip them: a
  // column of a has 12 entries, plus beta on the diagonal in the lag's
  // columns, a column of b 12 plus 1 - beta (issue #14: perf put 41 % of
  // the samples of a replay of the default job's log in these products, and
  // 102 of a's 324 entries are those zeros; callgrind: 13 % fewer
  // instructions a solve). The same products up to rounding, not the same digits: a sum
  // without its zero terms is grouped differently in the vector units.
  // At a fixed size the answer is known when compiling (12: never, 18:
  // always), so the unlagged sizes run the code they ran before, with no
  // test (callgrind: a runtime test here cost the N = 5 solve 1.6 % more
  // instructions).
  static bool lagged(const Mpc::Riccati& q) {
    if constexpr (NZ != Eigen::Dynamic) {
      return NZ > 12;
    } else {
      return zs(q) > 12;
    }
  }
  static TZ timesA(const Mpc::Riccati& q, const TZ& p, const AZ& a) {
    TZ out(zs(q), zs(q));
    for (int j = 0; j < q.unit; ++j) out.col(j) = p.col(j);
    if constexpr (kFixed) {  // p.leftCols<12>() a.col(j).head<12>(), plus beta p.col(j) in the lag's columns
      for (int j = q.unit; j < NZ; ++j) {
        combine<12, NZ>(p.data(), a.col(j).data(), 0, NZ, out.col(j).data());
        if (lagged(q) && j >= 12) out.col(j) += q.beta * p.col(j);
      }
      return out;
    }
    if (!lagged(q)) {
      for (int j = q.unit; j < zs(q); ++j) out.col(j) = p.lazyProduct(a.col(j));
      return out;
    }
    for (int j = q.unit; j < zs(q); ++j) {
      out.col(j) = p.template leftCols<12>().lazyProduct(a.col(j).template head<12>());
      if (j >= 12) out.col(j) += q.beta * p.col(j);
    }
    return out;
  }
  static TUZ transposeTimesA(const Mpc::Riccati& q, const TZU& b, const AZ& a, const double* at) {
    if constexpr (kFixed) {
      // Its transpose a^T b, column c a loop over j of a's column j dot b's
      // column c: over a's rows transposed (at), contiguous in j.
      TZU t;
      for (int c = 0; c < NU; ++c) {
        combine<12, NZ>(at, b.col(c).data(), 0, NZ, t.col(c).data());  // all rows: a fixed-length loop
        for (int j = 0; j < q.unit; ++j) t(j, c) = b(j, c);
        if (lagged(q)) {
          for (int j = 12; j < NZ; ++j) t(j, c) += q.beta * b(j, c);
        }
      }
      return t.transpose();
    }
    TUZ out(us(q), zs(q));
    for (int j = 0; j < q.unit; ++j) out.col(j) = b.row(j).transpose();
    if (!lagged(q)) {
      for (int j = q.unit; j < zs(q); ++j) out.col(j) = b.transpose().lazyProduct(a.col(j));
      return out;
    }
    for (int j = q.unit; j < zs(q); ++j) {
      out.col(j) = b.template topRows<12>().transpose().lazyProduct(a.col(j).template head<12>());
      if (j >= 12) out.col(j) += q.beta * b.row(j).transpose();
    }
    return out;
  }
  // a^T m's (i, j), the same way.
  static double aTm(const Mpc::Riccati& q, const AZ& a, const TZ& m, int i, int j) {
    if (i < q.unit) return m(i, j);
    if (!lagged(q)) return a.col(i).dot(m.col(j));
    const double v = a.col(i).template head<12>().dot(m.col(j).template head<12>());
    return i >= 12 ? v + q.beta * m(i, j) : v;
  }
  // Column j of a^T m: aTm(q, a, m, i, j) into col[i] for every i, as one
  // loop over i (fixed sizes; at: stageAT). The whole column, though the
  // callers keep only i >= j: a loop of fixed length, with no start to
  // test, took less time than the triangle's.
  static void aTmColumn(const Mpc::Riccati& q, const double* at, const TZ& m, int j, double* col) {
    combine<12, NZ>(at, m.col(j).data(), 0, NZ, col);
    for (int i = 0; i < q.unit; ++i) col[i] = m(i, j);
    if (lagged(q)) {
      for (int i = 12; i < NZ; ++i) col[i] += q.beta * m(i, j);
    }
  }
  // *out = full's lower triangle and its mirror image (full's upper ignored).
  static void lowerMirrored(const TZ& full, TZ* out) {
    for (int j = 0; j < NZ; ++j) {
      for (int i = j; i < NZ; ++i) (*out)(i, j) = (*out)(j, i) = full(i, j);
    }
  }
  // a^T v.
  static VZ aTv(const Mpc::Riccati& q, const AZ& a, const double* at, const VZ& v) {
    if constexpr (kFixed) {
      VZ out;
      combine<12, NZ>(at, v.data(), 0, NZ, out.data());
      if (lagged(q)) {
        for (int i = 12; i < NZ; ++i) out(i) += q.beta * v(i);
      }
      return out;
    }
    if (!lagged(q)) return a.transpose().lazyProduct(v);
    VZ out(zs(q));
    out.template head<12>() = a.template topLeftCorner<12, 12>().transpose().lazyProduct(v.template head<12>());
    for (int i = 12; i < zs(q); ++i) out(i) = a.col(i).template head<12>().dot(v.template head<12>()) + q.beta * v(i);
    return out;
  }
  // p b.
  static TZU timesB(const Mpc::Riccati& q, const TZ& p, const BZ& b) {
    if constexpr (kFixed) {
      TZU out;
      for (int c = 0; c < NU; ++c) {
        combine<12, NZ>(p.data(), b.col(c).data(), 0, NZ, out.col(c).data());
        if (lagged(q)) out.col(c) += (1.0 - q.beta) * p.col(12 + c);
      }
      return out;
    }
    if (!lagged(q)) return p.lazyProduct(b);
    TZU out = p.template leftCols<12>().lazyProduct(b.template topRows<12>());
    for (int i = 0; i < us(q); ++i) out.col(i) += (1.0 - q.beta) * p.col(12 + i);
    return out;
  }
  // b's column i dot m's column j (m with nz rows).
  template <typename M>
  static double bTm(const Mpc::Riccati& q, const BZ& b, const M& m, int i, int j) {
    if (!lagged(q)) return b.col(i).dot(m.col(j));
    return b.col(i).template head<12>().dot(m.col(j).template head<12>()) + (1.0 - q.beta) * m(12 + i, j);
  }
  // b^T v.
  static VU bTv(const Mpc::Riccati& q, const BZ& b, const VZ& v) {
    if (!lagged(q)) return b.transpose().lazyProduct(v);
    VU out = b.template topRows<12>().transpose().lazyProduct(v.template head<12>());
    out += (1.0 - q.beta) * v.tail(us(q));
    return out;
  }
  // a dz + b du: the state's next perturbation.
  static VZ propagate(const Mpc::Riccati& q, const AZ& a, const BZ& b, const VZ& dz, const VU& du) {
    if constexpr (kFixed) {
      VZ out;
      std::array<double, 12> x, y;
      combine<NZ, NZ>(a.data(), dz.data(), 0, 12, x.data());
      combine<NU, NZ>(b.data(), du.data(), 0, 12, y.data());
      for (int i = 0; i < 12; ++i) out(i) = x[static_cast<size_t>(i)] + y[static_cast<size_t>(i)];
      if (lagged(q)) out.template tail<NU>() = q.beta * dz.template tail<NU>() + (1.0 - q.beta) * du;
      return out;
    }
    if (!lagged(q)) return VZ(a.lazyProduct(dz) + b.lazyProduct(du));
    VZ out(zs(q));
    out.template head<12>() = a.template topRows<12>().lazyProduct(dz) + b.template topRows<12>().lazyProduct(du);
    out.tail(us(q)) = q.beta * dz.tail(us(q)) + (1.0 - q.beta) * du;
    return out;
  }

  // The cost-to-go of z_k (W, w) from that of z_{k+1} (*p, *pv) with the
  // stage's move u = gain z + feed, f = B^T P A: W = A^T P A + f^T gain,
  // w = A^T pv + f^T feed (valid for any gain whose free rows are optimal),
  // plus the state cost of z_k.
  static void costToGo(const Mpc::Shared& s, const Mpc::Riccati& q, int k, const AZ& a, const TUZ& f,
                       const TUZ& gain, const VU& feed, TZ* p, VZ* pv) {
    const bool last = k == q.nh - 1;  // A^T P A and A^T pv: the Gramian's (Riccati::ata_last)
    const double* at = stageAT(q, static_cast<size_t>(k));
    const TZ pa = last ? TZ() : timesA(q, *p, a);
    *pv = last ? VZ(VZ(q.atpv_last) + f.transpose().lazyProduct(feed))
               : VZ(aTv(q, a, at, *pv) + f.transpose().lazyProduct(feed));
    // W is symmetric (f^T gain = -f^T H^-1 f): its lower triangle, mirrored.
    if constexpr (kFixed) {
      const TZU ft = f.transpose();  // f.col(i).dot(gain.col(j)) as a loop over i
      TZ full;
      for (int j = 0; j < NZ; ++j) {
        if (last) {
          full.col(j) = q.ata_last.col(j);
        } else {
          aTmColumn(q, at, pa, j, full.col(j).data());
        }
        VZ fg;
        combine<NU, NZ>(ft.data(), gain.col(j).data(), 0, NZ, fg.data());
        full.col(j) += fg;
      }
      lowerMirrored(full, p);
      addStage(s, k, q.r, p, pv);
      return;
    }
    for (int j = 0; j < zs(q); ++j) {
      for (int i = j; i < zs(q); ++i) {
        const double v = (last ? q.ata_last(i, j) : aTm(q, a, pa, i, j)) + f.col(i).dot(gain.col(j));
        (*p)(i, j) = v;
        (*p)(j, i) = v;
      }
    }
    addStage(s, k, q.r, p, pv);
  }

  // gain = -H^-1 f and feed = -H^-1 g by a Cholesky factorisation in
  // fixed-size loops: Eigen's LLT::solve with a matrix right-hand side goes
  // through its blocked triangular solver, which cost more than the
  // factorisation at 6 x 12 (issue #14). False when H is not positive
  // definite (a pivot not above zero, as LLT's NumericalIssue).
  static bool solveStage(TU h, const TUZ& f, const VU& g, TUZ* gain, VU* feed) {
    const int n = static_cast<int>(h.rows());
    VU inv(n);  // 1 / L_jj
    // Unrolled at the fixed size (n = 6): the same operations in the same order.
#pragma GCC unroll 16
    for (int j = 0; j < n; ++j) {
      double d = h(j, j);
#pragma GCC unroll 16
      for (int k = 0; k < j; ++k) d -= h(j, k) * h(j, k);
      if (!(d > 0.0)) return false;
      inv(j) = 1.0 / std::sqrt(d);
#pragma GCC unroll 16
      for (int i = j + 1; i < n; ++i) {
        double v = h(i, j);
#pragma GCC unroll 16
        for (int k = 0; k < j; ++k) v -= h(i, k) * h(j, k);
        h(i, j) = v * inv(j);
      }
    }
    // The right-hand side transposed: gain's rows are its columns, each
    // contiguous, so that the row operations below vectorise (the row of a
    // column-major 6 x nz matrix is strided). The same operations on each
    // entry, in the same order: the same values (issue #14).
    TZU gt = -f.transpose();
    *feed = -g;
#pragma GCC unroll 16
    for (int i = 0; i < n; ++i) {  // L y = rhs
#pragma GCC unroll 16
      for (int k = 0; k < i; ++k) {
        gt.col(i) -= h(i, k) * gt.col(k);
        (*feed)(i) -= h(i, k) * (*feed)(k);
      }
      gt.col(i) *= inv(i);
      (*feed)(i) *= inv(i);
    }
#pragma GCC unroll 16
    for (int i = n - 1; i >= 0; --i) {  // L^T x = y
#pragma GCC unroll 16
      for (int k = i + 1; k < n; ++k) {
        gt.col(i) -= h(k, i) * gt.col(k);
        (*feed)(i) -= h(k, i) * (*feed)(k);
      }
      gt.col(i) *= inv(i);
      (*feed)(i) *= inv(i);
    }
    *gain = gt.transpose();
    return true;
  }

  // Stage k's damped step problem in its move, given the cost-to-go (p, pv)
  // of z_{k+1}: Hessian h = R0 + B^T P B + damping, cross term f = B^T P A,
  // gradient g = g_s + B^T pv. Both steps build it the same way; with
  // `lower` only h's lower triangle and diagonal (all that solveStage's
  // Cholesky factorisation reads: 21 of its 36 entries, the same values).
  static void stageModel(const Mpc::Riccati& q, int k, const AZ& a, const TZ& p, const VZ& pv, TU* h, TUZ* f,
                         VU* g, bool lower) {
    const BZ b = stageB(q, static_cast<size_t>(k));
    undampedStageModel(q, k, a, b, timesB(q, p, b), pv, h, f, g, lower);
    h->diagonal() += q.damping.segment(k * us(q), us(q));
  }
  // The same without the damping, from pb = P B (the Gramian has it).
  static void undampedStageModel(const Mpc::Riccati& q, int k, const AZ& a, const BZ& b, const TZU& pb, const VZ& pv,
                                 TU* h, TUZ* f, VU* g, bool lower) {
    const size_t sk = static_cast<size_t>(k);
    *h = q.r0[sk];
    if constexpr (kFixed) {  // b^T pb column by column over b's rows transposed (bt), as bTm gives it
      const double* bt = q.bt[sk].data();
      for (int j = 0; j < NU; ++j) {
        VU v;
        combine<12, NU>(bt, pb.col(j).data(), 0, NU, v.data());
        if (lagged(q)) v += (1.0 - q.beta) * pb.col(j).template tail<NU>();
        for (int i = lower ? j : 0; i < NU; ++i) (*h)(i, j) += v(i);
      }
    } else if (lower) {
      for (int j = 0; j < us(q); ++j) {
        for (int i = j; i < us(q); ++i) (*h)(i, j) += bTm(q, b, pb, i, j);
      }
    } else if (!lagged(q)) {
      *h += b.transpose().lazyProduct(pb);
    } else {
      for (int j = 0; j < us(q); ++j) {
        for (int i = 0; i < us(q); ++i) (*h)(i, j) += bTm(q, b, pb, i, j);
      }
    }
    *f = transposeTimesA(q, pb, a, stageAT(q, sk));
    *g = q.gs[sk] + bTv(q, b, pv);
  }

  // The damped step: dx minimises |r + J dx|^2 + dx^T diag(damping) dx.
  // False when a stage's Hessian is not positive definite. `model`:
  // |r|^2 - |r + J dx|^2, the decrease the linear model predicts.
  static bool step(const Mpc::Shared& s, Mpc::Riccati* qp, double* model) {
    Mpc::Riccati& q = *qp;
    const int nh = q.nh;
    TZ p = q.w_end;
    VZ pv = q.mu_end;
    for (int k = nh - 1; k >= 0; --k) {
      const AZ a = stageA(q, static_cast<size_t>(k));
      TU h;
      TUZ f;
      VU g;
      if (k == nh - 1) {  // the Gramian's products of P_N (Riccati::h_last)
        h = q.h_last;
        h.diagonal() += q.damping.segment(k * us(q), us(q));
        f = q.f_last;
        g = q.g_last;
      } else {
        stageModel(q, k, a, p, pv, &h, &f, &g, true);
      }
      TUZ gain;
      VU feed;
      if (!solveStage(h, f, g, &gain, &feed)) return false;
      q.gain[static_cast<size_t>(k)] = gain;
      q.feed[static_cast<size_t>(k)] = feed;
      if (k == 0) break;
      costToGo(s, q, k, a, f, gain, feed, &p, &pv);
    }
    // Forward: the moves, the states and the predicted decrease.
    *model = forward(s, &q, true);
    return q.dx.allFinite();
  }

  // The constrained step (solver "riccati_qp"): dx minimises the same damped
  // model subject to the backed-off box on every move and the rows of (18)
  // on the first, so that x + dx is feasible. The stages after the first
  // hold only the box: an active set over them (a move at a bound is fixed
  // there and eliminated from its stage's Hessian), one backward and one
  // forward sweep per pass; moves that leave the box are fixed at the bound
  // they cross, then moves held at a bound that pulls inward are released,
  // until neither happens (the QP's optimum) or `max_passes` (then the later
  // moves are clamped into the box; x + dx is still feasible). The first
  // move's problem, with the later stages' cost-to-go, is a small dense QP.
  static bool constrainedStep(const Mpc::Shared& s, Mpc::Riccati* qp, double* model, int max_passes) {
    Mpc::Riccati& q = *qp;
    const int n = us(q), nh = q.nh;
    bool optimal = false;
    // The stages after `from` are as the last pass left them (no move of
    // theirs was fixed or freed): the sweep starts at `from`, from the
    // cost-to-go it stored there. The same values as a full sweep.
    int from = nh - 1;
    for (int pass = 0; pass < max_passes; ++pass) {
      TZ p = from == nh - 1 ? TZ(q.w_end) : TZ(q.ps[static_cast<size_t>(from)]);
      VZ pv = from == nh - 1 ? VZ(q.mu_end) : VZ(q.pvs[static_cast<size_t>(from)]);
      for (int k = from; k >= 0; --k) {
        const size_t sk = static_cast<size_t>(k);
        q.ps[sk] = p;
        q.pvs[sk] = pv;
        const AZ a = stageA(q, sk);
        TU h;
        TUZ f;
        VU g;
        stageModel(q, k, a, p, pv, &h, &f, &g, false);
        q.hs[sk] = h;
        q.fs[sk] = f;
        q.gks[sk] = g;
        if (k == 0) break;
        // The fixed moves at their bounds, the free ones solved for.
        VU val = VU::Zero(n);
        for (int i = 0; i < n; ++i) {
          const signed char st = q.act[static_cast<size_t>(k * n + i)];
          if (st != 0) val(i) = st > 0 ? q.dhi(k * n + i) : q.dlo(k * n + i);
        }
        TU hm = h;
        TUZ fm = f;
        VU gm = g + h * val;
        for (int i = 0; i < n; ++i) {
          if (q.act[static_cast<size_t>(k * n + i)] == 0) continue;
          hm.row(i).setZero();
          hm.col(i).setZero();
          hm(i, i) = 1.0;
          fm.row(i).setZero();
          gm(i) = -val(i);
        }
        TUZ gain;
        VU feed;
        if (!solveStage(hm, fm, gm, &gain, &feed)) return false;
        q.gain[sk] = gain;
        q.feed[sk] = feed;
        costToGo(s, q, k, a, f, gain, feed, &p, &pv);  // gain's fixed rows are 0
      }
      // The first move: box and (18) with the later stages' cost-to-go.
      SmallQp& qp0 = q.qp0;
      qp0.h = q.hs[0];
      qp0.g = q.gks[0];
      qp0.lo = q.dlo.head(n);
      qp0.hi = q.dhi.head(n);
      SmallQp::Vec d0 = SmallQp::Vec::Zero(n);
      if (!solveSmallQp(qp0, &d0).ok) return false;
      // Forward: the moves, and which of the later ones break the box or
      // are held where they pull inward.
      VZ dz = VZ::Zero(zs(q));
      bool crossed = false, released = false;
      int changed = 0;  // the last stage whose working set changes
      for (int k = 0; k < nh; ++k) {
        const size_t sk = static_cast<size_t>(k);
        const VU du = k == 0 ? VU(d0) : VU(TUZ(q.gain[sk]) * dz + VU(q.feed[sk]));
        q.dx.segment(k * n, n) = du;
        if (k > 0) {
          const VU grad = TU(q.hs[sk]) * du + TUZ(q.fs[sk]) * dz + VU(q.gks[sk]);
          for (int i = 0; i < n; ++i) {
            const int j = k * n + i;
            signed char& st = q.act[static_cast<size_t>(j)];
            if (st == 0) {
              if (du(i) > q.dhi(j) + 1e-9) st = 1, crossed = true, changed = k;
              if (du(i) < q.dlo(j) - 1e-9) st = -1, crossed = true, changed = k;
            } else if ((st == 1 && grad(i) > 0.0) || (st == -1 && grad(i) < 0.0)) {
              released = true;
            }
            q.qgrad(j) = grad(i);
          }
        }
        dz = propagate(q, stageA(q, sk), stageB(q, sk), dz, du);
      }
      if (!crossed && !released) {
        optimal = true;
        break;
      }
      if (!crossed) {
        // Only when no move broke the box: release those held where they pull inward.
        for (int j = n; j < nh * n; ++j) {
          signed char& st = q.act[static_cast<size_t>(j)];
          if ((st == 1 && q.qgrad(j) > 0.0) || (st == -1 && q.qgrad(j) < 0.0)) st = 0, changed = j / n;
        }
      }
      from = changed;
    }
    q.optimal = optimal;
    if (!optimal) {
      for (int j = n; j < nh * n; ++j) q.dx(j) = std::clamp(q.dx(j), q.dlo(j), q.dhi(j));
    }
    *model = forward(s, &q, false);
    return q.dx.allFinite();
  }

  // The forward sweep: with `feedback` the moves du_k = gain_k dz_k + feed_k
  // into q.dx, else the moves already in q.dx; the states they give, and the
  // predicted decrease |r|^2 - |r + J dx|^2 = -(2 r^T J dx + |J dx|^2), term
  // by term.
  static double forward(const Mpc::Shared& s, Mpc::Riccati* qp, bool feedback) {
    Mpc::Riccati& q = *qp;
    const int n = us(q), nh = q.nh;
    VZ dz = VZ::Zero(zs(q));
    double dec = 0.0;
    for (int k = 0; k < nh; ++k) {
      const size_t sk = static_cast<size_t>(k);
      if (feedback) q.dx.segment(k * n, n) = TUZ(q.gain[sk]) * dz + VU(q.feed[sk]);
      const VU du = q.dx.segment(k * n, n);
      dec -= 2.0 * q.gs[sk].dot(du) + du.dot(q.r0[sk] * du);
      dz = propagate(q, stageA(q, sk), stageB(q, sk), dz, du);
      const State jx = s.sqrt_q.cwiseProduct(dz.template head<12>());
      dec -= 2.0 * q.r.template segment<12>(12 * k).dot(jx) + jx.squaredNorm();
    }
    const State jt = s.terminal_g.lazyProduct(dz.template head<12>());
    dec -= 2.0 * q.r.template segment<12>(12 * nh).dot(jt) + jt.squaredNorm();
    return dec;
  }
};

// The sizes dispatch runs as fixed-size sweeps (the rest: dynamic sizes).
bool fixedSizes(const Mpc::Riccati& q) { return q.n == 6 && (q.nz == 12 || q.nz == 18); }

template <typename F>
auto dispatch(const Mpc::Riccati& q, F&& f) {
  if (fixedSizes(q)) return q.nz == 12 ? f(Sweeps<12, 6>{}) : f(Sweeps<18, 6>{});
  return f(Sweeps<Eigen::Dynamic, Eigen::Dynamic>{});
}

}  // namespace

void Mpc::makeRiccati() {
  auto rc = std::make_unique<Riccati>();
  Riccati& q = *rc;
  const Shared& s = *shared_;
  q.nh = options_.horizon;
  q.n = n_;
  q.nz = s.lag ? 12 + n_ : 12;
  if (s.lag) {
    q.beta = s.lag_over_stage.beta;  // the plan's lag (mpc.cpp), not computed again
    q.alpha = s.lag_over_stage.alpha;
  }
  int row = 12 * (q.nh + 1);
  size_t scratch = 0;
  for (size_t c = 1; c < costs_.size(); ++c) {
    if (cost_blocks_[c].size() != 1) throw std::logic_error("Mpc: the Riccati step needs single-stage terms");
    q.terms.push_back({static_cast<int>(c), cost_blocks_[c][0], row});
    row += costs_[c]->num_residuals();
    scratch = std::max(scratch, static_cast<size_t>(costs_[c]->num_residuals() * n_));
  }
  q.rows = row;
  q.jac_scratch.assign(scratch, 0.0);
  const size_t nh = static_cast<size_t>(q.nh);
  q.a.assign(nh, MatZ::Zero(q.nz, q.nz));
  q.at.assign(nh, MatZ::Zero(q.nz, 12));
  q.bt.assign(nh, MatNZ::Zero(n_, 12));
  q.b.assign(nh, MatZN::Zero(q.nz, n_));
  if (s.lag) {
    // The lag's rows, the same at every stage and linearisation: set once;
    // each linearisation writes only the blocks of Phi and Gamma.
    for (size_t k = 0; k < nh; ++k) {
      q.a[k].bottomRightCorner(n_, n_).diagonal().setConstant(q.beta);
      q.b[k].bottomRows(n_).diagonal().setConstant(1.0 - q.beta);
    }
  }
  q.r0.assign(nh, MatN::Zero(n_, n_));
  q.gs.assign(nh, VecN::Zero(n_));
  q.gain.assign(nh, MatNZ::Zero(n_, q.nz));
  q.feed.assign(nh, VecN::Zero(n_));
  const int p = q.nh * n_;
  for (Eigen::VectorXd* v : {&q.diag, &q.grad, &q.scaling, &q.damping, &q.dx, &q.x, &q.x_new}) v->setZero(p);
  q.r.setZero(q.rows);
  q.r_new.setZero(q.rows);
  q.ptrs.assign(nh, nullptr);
  q.hs.assign(nh, MatN::Zero(n_, n_));
  q.fs.assign(nh, MatNZ::Zero(n_, q.nz));
  q.gks.assign(nh, VecN::Zero(n_));
  q.ps.assign(nh, MatZ::Zero(q.nz, q.nz));
  q.pvs.assign(nh, VecZ::Zero(q.nz));
  for (Eigen::VectorXd* v : {&q.lo, &q.hi, &q.dlo, &q.dhi, &q.qgrad}) v->setZero(p);
  q.act.assign(static_cast<size_t>(p), 0);
  q.qp0.h = SmallQp::Mat::Zero(n_, n_);
  for (SmallQp::Vec* v : {&q.qp0.g, &q.qp0.lo, &q.qp0.hi}) v->setZero(n_);
  for (SmallQp::Vec& c : q.qp0.c) c.setZero(n_);
  riccati_ = std::move(rc);
}

HOLDFAST_VECTOR_CLONES MpcSummary Mpc::solveRiccati(const std::atomic<bool>* abort) {
  Riccati& q = *riccati_;
  const Shared& s = *shared_;
  const int nh = q.nh, n = q.n, nz = q.nz;
  const auto aborted = [&] { return abort != nullptr && abort->load(std::memory_order_relaxed); };

  // All residuals at `plan` (and with `lin` the linearisation): false when a
  // residual is not finite or the solve was aborted. With `lower`, a trial
  // whose stage terms alone (they read only the moves) already sum to
  // `refuse_at` or more is refused without its rollout: *lower is set to that
  // sum, a lower bound of the squared norm, and the rollout's rows are left
  // as they were (issue #14; the iterates are the same).
  const double never = std::numeric_limits<double>::infinity();
  const auto evaluate = [&](const Eigen::VectorXd& plan, Eigen::VectorXd* res, bool lin,
                            Shared::Pass pass = Shared::Pass::kPlain, double refuse_at = 0.0, double* lower = nullptr) {
    if (aborted()) return false;
    for (int k = 0; k < nh; ++k) q.ptrs[static_cast<size_t>(k)] = plan.data() + k * n;
    if (lin) {
      for (int k = 0; k < nh; ++k) {
        q.r0[static_cast<size_t>(k)].setZero();
        q.gs[static_cast<size_t>(k)].setZero();
      }
    }
    for (const Riccati::StageTerm& t : q.terms) {
      const ceres::CostFunction& cf = *costs_[static_cast<size_t>(t.cost)];
      const int m = cf.num_residuals();
      const double* block = plan.data() + t.stage * n;
      double* jac = q.jac_scratch.data();
      if (!cf.Evaluate(&block, res->data() + t.row, lin ? &jac : nullptr)) return false;
      if (lin) {
        // J^T J and J^T r of the term (row-major m x n), row by row over
        // each row's nonzero entries: the box's and the effort's rows have
        // one, (18)'s are single rows, and the hinges' inactive rows none.
        // Each sum runs over the rows in order, as the dense product's
        // would, less its zero terms: the same values (issue #14).
        MatN jtj = MatN::Zero(n, n);
        VecN jtr = VecN::Zero(n);
        std::array<int, model::kMaxThrusters> nzc{};
        for (int row = 0; row < m; ++row) {
          const double* jr = jac + row * n;
          int c = 0;
          for (int i = 0; i < n; ++i) {
            if (jr[i] != 0.0) nzc[static_cast<size_t>(c++)] = i;
          }
          const double rr = (*res)(t.row + row);
          for (int ia = 0; ia < c; ++ia) {
            const int a = nzc[static_cast<size_t>(ia)];
            jtr(a) += jr[a] * rr;
            for (int ib = 0; ib < c; ++ib) {
              const int b = nzc[static_cast<size_t>(ib)];
              jtj(a, b) += jr[a] * jr[b];
            }
          }
        }
        q.r0[static_cast<size_t>(t.stage)] += jtj;
        q.gs[static_cast<size_t>(t.stage)] += jtr;
      }
    }
    if (lower != nullptr) {
      const int first = 12 * (nh + 1);
      const double stages = res->segment(first, q.rows - first).squaredNorm();
      if (stages >= refuse_at) {
        *lower = stages;
        s.recorded = false;
        return true;
      }
      *lower = -1.0;
    }
    if (!s.rollout(q.ptrs.data(), res->data(), lin, pass)) return false;
    if (!res->allFinite()) return false;
    if (!lin) return true;
    // The stage dynamics of dz; a's and b's first 12 rows transposed (at,
    // bt) for the fixed-size sweeps only, which read them.
    const bool transposed = fixedSizes(q);
    for (int k = 0; k < nh; ++k) {
      const model::Mat12& phi = s.phi[static_cast<size_t>(k)];
      const model::Mat12xN& gamma = s.gamma[static_cast<size_t>(k)];
      MatZ& a = q.a[static_cast<size_t>(k)];
      MatZN& b = q.b[static_cast<size_t>(k)];
      if (!s.lag) {
        a = phi;
        b = gamma;
      } else {
        // The lag's rows ([0, beta I] and (1 - beta) I) are makeRiccati's.
        a.topLeftCorner<12, 12>() = phi;
        a.topRightCorner(12, n) = q.alpha * gamma;
        b.topRows<12>() = (1.0 - q.alpha) * gamma;
      }
      if (transposed) {
        q.at[static_cast<size_t>(k)] = a.topRows<12>().transpose();
        q.bt[static_cast<size_t>(k)] = b.topRows<12>().transpose();
      }
    }
    // The position's columns of every a: unit vectors (exactly, as the
    // model's Jacobian makes them), else the sweeps use none.
    q.unit = 3;
    for (int k = 0; k < nh && q.unit > 0; ++k) {
      const MatZ& a = q.a[static_cast<size_t>(k)];
      for (int j = 0; j < 3; ++j) {
        for (int i = 0; i < nz; ++i) {
          if (a(i, j) != (i == j ? 1.0 : 0.0)) q.unit = 0;
        }
      }
    }
    dispatch(q, [&](auto k) { decltype(k)::gramian(s, &q, *res); });
    return true;
  };
  const bool constrained = options_.backend == SolverBackend::kRiccatiQp;
  // The constrained step's bounds: the backed-off box of makePlanFeasible()
  // (a failed thruster: pinned at its one value).
  if (constrained) {
    for (int k = 0; k < nh; ++k) {
      for (int i = 0; i < n; ++i) {
        double lo = 0.0, hi = 0.0;
        s.backedOff(i, &lo, &hi);
        q.lo(k * n + i) = lo;
        q.hi(k * n + i) = std::max(lo, hi);
      }
    }
  }
  // Per iteration: the step's bounds from the plan (never excluding dx = 0,
  // which the warm start's feasibility makes true up to rounding), the
  // later stages' first active set (moves at a bound that the gradient
  // pushes out of the box and, after the first step, those the last step
  // ended holding there: issue #14, fewer passes and iterations) and the
  // first move's rows of (18).
  const auto prepareStep = [&](bool warm) {
    for (Eigen::Index j = 0; j < q.x.size(); ++j) {
      q.dlo(j) = std::min(0.0, q.lo(j) - q.x(j));
      q.dhi(j) = std::max(0.0, q.hi(j) - q.x(j));
      // A later move at a bound joins the first working set when the
      // gradient pushes it out of the box or, with `warm`, when the last
      // step's final set held it there (it is still at that bound).
      const signed char was = warm ? q.act[static_cast<size_t>(j)] : 0;
      signed char st = 0;
      if (q.hi(j) - q.lo(j) <= 0.0) {
        st = 2;
      } else if (j >= n && q.dhi(j) <= 1e-12 && (q.grad(j) < 0.0 || was == 1)) {
        st = 1;
      } else if (j >= n && q.dlo(j) >= -1e-12 && (q.grad(j) > 0.0 || was == -1)) {
        st = -1;
      }
      q.act[static_cast<size_t>(j)] = st;
      if (st == 2) q.dlo(j) = q.dhi(j) = q.lo(j) - q.x(j);
    }
    q.qp0.rows = 0;
    for (const Shared::ContractionRow& c : s.rows) {
      if (!c.active) continue;
      const int r = q.qp0.rows++;
      q.qp0.c[r] = c.a_unit;
      q.qp0.e[r] = std::max(0.0, c.a_dot_uomega - c.backoff - c.a_unit.dot(q.x.head(n)));
    }
  };
  const auto step = [&](double* model, bool later) {
    if (!constrained) return dispatch(q, [&](auto k) { return decltype(k)::step(s, &q, model); });
    prepareStep(options_.qp_warm_working_set && later);
    return dispatch(q, [&](auto k) { return decltype(k)::constrainedStep(s, &q, model, options_.qp_passes); });
  };
  // The gradient test: with the box in the step, the gradient's components
  // that push a move out of the box at its bound do not count.
  const auto projected = [&](Eigen::Index j) {
    const double g = q.grad(j);
    if (!constrained) return g;
    if (q.hi(j) - q.lo(j) <= 0.0) return 0.0;
    if (q.x(j) >= q.hi(j) - 1e-12 && g < 0.0) return 0.0;
    if (q.x(j) <= q.lo(j) + 1e-12 && g > 0.0) return 0.0;
    return g;
  };

  MpcSummary out;
  for (size_t i = 0; i < plan_.size(); ++i) q.x(static_cast<Eigen::Index>(i)) = plan_[i];
  // TinySolver::Update: the linearisation, the scaled gradient's norm, the cost.
  int iterations = 0;
  double cost = 0.0, gradient_max_norm = 0.0;
  // After an accepted step q.x is the trial just rolled out (Pass::kRecord):
  // it is linearised from that record, not integrated again.
  const auto update = [&](Shared::Pass pass) {
    if (!evaluate(q.x, &q.r, true, pass)) return false;
    if (iterations == 0) q.scaling = (1.0 + q.diag.array().sqrt()).inverse();
    gradient_max_norm = 0.0;
    for (Eigen::Index j = 0; j < q.grad.size(); ++j) {
      gradient_max_norm = std::max(gradient_max_norm, std::abs(q.scaling(j) * projected(j)));
    }
    cost = 0.5 * q.r.squaredNorm();
    return true;
  };
  if (!update(Shared::Pass::kPlain)) {
    out.aborted = aborted();
    out.termination = "FAILURE (warm start does not evaluate)";
    return out;
  }
  // TinySolver's options as solveTiny sets them; the warm start's cost scales
  // the function tolerance.
  const int max_iterations = options_.max_iterations + 1;
  const double function_tolerance = options_.function_tolerance * (1.0 + cost);
  const double gradient_tolerance = 1e-10, parameter_tolerance = 1e-10;
  const double cost_threshold = std::numeric_limits<double>::epsilon();
  const char* termination = "NO_CONVERGENCE";
  out.initial_cost = cost;
  bool done = false;
  if (gradient_max_norm < gradient_tolerance) {
    termination = "CONVERGENCE (gradient)";
    done = true;
  } else if (cost < cost_threshold) {
    termination = "CONVERGENCE (cost)";
    done = true;
  }
  double u = 1.0 / options_.initial_trust_region_radius, v = 2.0;
  if (!done) {
    for (iterations = 1; iterations < max_iterations; ++iterations) {
      if (aborted()) break;
      // In TinySolver's scaled variables the damping is u clamp(jtj_ii); here
      // it acts on dx = scaling * step, so it is divided by scaling^2.
      for (Eigen::Index i = 0; i < q.diag.size(); ++i) {
        const double s2 = q.scaling(i) * q.scaling(i);
        q.damping(i) = u * std::min(std::max(s2 * q.diag(i), 1e-6), 1e32) / s2;
      }
      double model_change = 0.0;
      bool solved = step(&model_change, iterations > 1);
      if (constrained && solved && !(model_change > 0.0)) {
        // The step problem's optimum is dx = 0: a stationary point of the
        // constrained problem. A step whose active set did not settle is
        // clamped into the box, which can leave it no descent at all:
        // refused (more damping).
        if (q.optimal) {
          termination = "CONVERGENCE (step)";
          break;
        }
        solved = false;
      }
      if (solved && q.dx.norm() < parameter_tolerance * (q.x.norm() + parameter_tolerance)) {
        termination = "CONVERGENCE (step)";
        break;
      }
      double new_sq = std::numeric_limits<double>::infinity();
      if (solved) {
        q.x_new = q.x + q.dx;
        if (constrained) q.x_new = q.x_new.cwiseMax(q.lo).cwiseMin(q.hi);
        // A trial that the moves' terms alone make cost more than the
        // refusal line (rho < 0, outside the function tolerance) is refused
        // as the full residuals would refuse it: the rollout is skipped.
        const double refuse_at = model_change > 0.0 ? 2.0 * cost + function_tolerance : never;
        double lower = -1.0;
        if (evaluate(q.x_new, &q.r_new, false, Shared::Pass::kRecord, refuse_at, &lower)) new_sq = lower >= 0.0 ? lower : q.r_new.squaredNorm();
        if (aborted()) break;
      }
      // TinySolver scores a failed evaluation with residuals of 1e100.
      if (!std::isfinite(new_sq)) new_sq = 1e200 * static_cast<double>(q.rows);
      const double cost_change = 2.0 * cost - new_sq;
      const double rho = solved ? cost_change / model_change : -1.0;
      if (rho > 0.0) {
        q.x = q.x_new;
        ++out.accepted_steps;
        if (std::abs(cost_change) < function_tolerance) {
          cost = 0.5 * new_sq;
          termination = "CONVERGENCE (cost change)";
          break;
        }
        if (iterations + 1 == max_iterations) {
          // The last iteration: TinySolver linearises here for the next
          // iteration's step and for its gradient test, and then stops at
          // the cap. The plan and its cost (the trial's residuals, the ones
          // the linearisation recomputes from the record) are final; the
          // linearisation is not made. Only the termination's name can
          // differ: NO_CONVERGENCE where TinySolver would find the last step
          // to land within the gradient tolerance (1e-10) of a stationary
          // point. 407 of the 1,000 solves of BM_LbmpcSolveWarm/5 (its closed
          // loop and its replay) stop at the cap (issue #14).
          cost = 0.5 * new_sq;
          if (cost < cost_threshold) termination = "CONVERGENCE (cost)";
          ++iterations;  // as the loop's own end leaves it
          break;
        }
        if (!update(Shared::Pass::kFromRecord)) break;
        if (gradient_max_norm < gradient_tolerance) {
          termination = "CONVERGENCE (gradient)";
          break;
        }
        if (cost < cost_threshold) {
          termination = "CONVERGENCE (cost)";
          break;
        }
        const double tmp = 2.0 * rho - 1.0;
        u *= std::max(1.0 / 3.0, 1.0 - tmp * tmp * tmp);
        v = 2.0;
      } else {
        if (std::abs(cost_change) < function_tolerance) {
          termination = "CONVERGENCE (cost change)";
          break;
        }
        u *= v;
        v *= 2.0;
      }
    }
  }
  out.iterations = iterations;
  out.cost = cost;
  out.termination = termination;
  out.aborted = aborted();
  out.usable = !out.aborted && std::isfinite(cost) && q.x.allFinite();
  if (out.usable) {
    for (size_t i = 0; i < plan_.size(); ++i) plan_[i] = q.x(static_cast<Eigen::Index>(i));
  }
  return out;
}

}  // namespace holdfast::control
