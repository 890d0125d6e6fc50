#include "common/model/allocation.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cstdio>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace holdfast::model {

AllocMatrix allocationFromGeometry(const std::vector<ThrusterGeometry>& thrusters) {
  if (thrusters.empty() || thrusters.size() > static_cast<size_t>(kMaxThrusters)) {
    throw std::invalid_argument("allocationFromGeometry: thruster count must be 1.." +
                                std::to_string(kMaxThrusters));
  }
  AllocMatrix s(6, static_cast<Eigen::Index>(thrusters.size()));
  for (size_t i = 0; i < thrusters.size(); ++i) {
    const Vec3 d = thrusters[i].direction.normalized();
    s.col(static_cast<Eigen::Index>(i)) << d, thrusters[i].position_m.cross(d);  // paper E4
  }
  return s;
}

AllocationAnalysis analyseAllocation(const AllocMatrix& s, double rank_tolerance) {
  AllocationAnalysis a;
  const Eigen::MatrixXd sm = s;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(sm, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::VectorXd sv = svd.singularValues();
  const double smax = sv.size() > 0 ? sv(0) : 0.0;
  const double tol = rank_tolerance * smax;
  Eigen::MatrixXd sigma_plus = Eigen::MatrixXd::Zero(sm.cols(), sm.rows());
  for (Eigen::Index i = 0; i < sv.size(); ++i) {
    a.singular_values.push_back(sv(i));
    if (sv(i) > tol && sv(i) > 0.0) {
      ++a.rank;
      sigma_plus(i, i) = 1.0 / sv(i);
    }
  }
  a.pinv = svd.matrixV() * sigma_plus * svd.matrixU().transpose();
  a.condition_number = a.rank == 6 ? smax / sv(5) : std::numeric_limits<double>::infinity();
  // rank of S S^T from its own SVD (mathematically equal to rank S; computed
  // separately because P-5 is stated for S S^T).
  const Eigen::MatrixXd sst = sm * sm.transpose();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd2(sst);
  const Eigen::VectorXd sv2 = svd2.singularValues();
  // Squaring S squares its singular values, but S S^T is only known to
  // rounding (~eps sigma_max), so the tolerance cannot go below that.
  const double rel2 = std::max(rank_tolerance * rank_tolerance,
                               64.0 * std::numeric_limits<double>::epsilon());
  const double tol2 = rel2 * (sv2.size() ? sv2(0) : 0.0);
  for (Eigen::Index i = 0; i < sv2.size(); ++i) {
    if (sv2(i) > tol2 && sv2(i) > 0.0) ++a.rank_sst;
  }
  a.j_plus = a.pinv.cwiseAbs().rowwise().sum().maxCoeff();
  return a;
}

Vec6 maxAxisForce(const AllocMatrix& s, double u_max) {
  return u_max * s.cwiseAbs().rowwise().sum();
}

double maxNormOverBox(const Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxThrusters>& a,
                      double u_max) {
  const int n = static_cast<int>(a.cols());
  double best = 0.0;
  for (unsigned mask = 0; mask < (1u << n); ++mask) {
    Vec3 f = Vec3::Zero();
    for (int j = 0; j < n; ++j) f += a.col(j) * (((mask >> j) & 1u) ? u_max : -u_max);
    best = std::max(best, f.norm());
  }
  return best;
}

std::string describeLostDirections(const AllocMatrix& s, double rank_tolerance) {
  const Eigen::MatrixXd sm = s;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(sm, Eigen::ComputeFullU);
  const Eigen::VectorXd sv = svd.singularValues();
  const double smax = sv.size() ? sv(0) : 0.0;
  const char* axes[6] = {"surge", "sway", "heave", "roll", "pitch", "yaw"};
  std::string out;
  for (Eigen::Index k = 0; k < 6; ++k) {
    const bool zero = k >= sv.size() || !(sv(k) > rank_tolerance * smax) || sv(k) == 0.0;
    if (!zero) continue;
    Eigen::VectorXd v = svd.matrixU().col(k);
    Eigen::Index big = 0;  // sign: the largest component positive
    v.cwiseAbs().maxCoeff(&big);
    if (v(big) < 0) v = -v;
    std::string part;
    for (int i = 0; i < 6; ++i) {
      if (std::abs(v(i)) < 0.05) continue;
      char buf[48];
      std::snprintf(buf, sizeof buf, "%s%s %.2f", part.empty() ? "" : ", ", axes[i], v(i));
      part += buf;
    }
    out += (out.empty() ? "" : "; ") + part;
  }
  return out;
}

Vec6 controllableShare(const AllocMatrix& s, double rank_tolerance) {
  const Eigen::MatrixXd sm = s;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(sm, Eigen::ComputeFullU);
  const Eigen::VectorXd sv = svd.singularValues();
  const double smax = sv.size() ? sv(0) : 0.0;
  Vec6 share = Vec6::Ones();
  for (Eigen::Index k = 0; k < 6; ++k) {
    const bool zero = k >= sv.size() || !(sv(k) > rank_tolerance * smax) || sv(k) == 0.0;
    if (!zero) continue;
    for (int i = 0; i < 6; ++i) share(i) -= svd.matrixU()(i, k) * svd.matrixU()(i, k);
  }
  return share.cwiseMax(0.0);
}

AllocMatrix withHealth(const AllocMatrix& s, const std::vector<bool>& healthy) {
  AllocMatrix out = s;
  for (Eigen::Index j = 0; j < s.cols(); ++j) {
    if (static_cast<size_t>(j) < healthy.size() && !healthy[static_cast<size_t>(j)]) {
      out.col(j).setZero();
    }
  }
  return out;
}

}  // namespace holdfast::model

namespace holdfast::model {

BoundedAllocation allocateBounded(const AllocMatrix& s, const Vec6& tau, const ThrustVec& lower,
                                  const ThrustVec& upper, const Vec6& axis_weight,
                                  double regularization) {
  using SquareN = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxThrusters, kMaxThrusters>;
  const Eigen::Index n = s.cols();
  const Vec6 w2 = axis_weight.cwiseProduct(axis_weight);
  // q(u) = 1/2 u^T Q u - c^T u
  SquareN q = s.transpose() * w2.asDiagonal() * s;
  double diag_max = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) diag_max = std::max(diag_max, q(i, i));
  for (Eigen::Index i = 0; i < n; ++i) q(i, i) += regularization * (1.0 + diag_max);
  const ThrustVec c = s.transpose() * w2.asDiagonal() * tau;

  BoundedAllocation out;
  ThrustVec u = q.ldlt().solve(c);
  Eigen::Matrix<bool, Eigen::Dynamic, 1, 0, kMaxThrusters, 1> active(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    u(i) = std::clamp(u(i), lower(i), upper(i));
    active(i) = u(i) <= lower(i) || u(i) >= upper(i);
  }
  const double tol = 1e-12 * (1.0 + c.cwiseAbs().maxCoeff());
  const int max_iter = static_cast<int>(4 * n + 10);
  int it = 0;
  for (; it < max_iter; ++it) {
    const ThrustVec g = q * u - c;
    // Newton step on the free variables.
    Eigen::Matrix<Eigen::Index, Eigen::Dynamic, 1, 0, kMaxThrusters, 1> free_idx(n);
    Eigen::Index nf = 0;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!active(i)) free_idx(nf++) = i;
    }
    ThrustVec p = ThrustVec::Zero(n);
    if (nf > 0) {
      SquareN qff(nf, nf);
      ThrustVec gf(nf);
      for (Eigen::Index a = 0; a < nf; ++a) {
        gf(a) = g(free_idx(a));
        for (Eigen::Index b = 0; b < nf; ++b) qff(a, b) = q(free_idx(a), free_idx(b));
      }
      const ThrustVec pf = qff.ldlt().solve(-gf);
      for (Eigen::Index a = 0; a < nf; ++a) p(free_idx(a)) = pf(a);
    }
    if (p.cwiseAbs().maxCoeff() <= 1e-13 * (1.0 + u.cwiseAbs().maxCoeff())) {
      // Stationary on the free set: release the bound with the worst multiplier.
      Eigen::Index release = -1;
      double worst = tol;
      for (Eigen::Index i = 0; i < n; ++i) {
        if (!active(i) || lower(i) >= upper(i)) continue;
        const double viol = u(i) <= lower(i) ? -g(i) : g(i);  // > 0: wants to leave the bound
        if (viol > worst) {
          worst = viol;
          release = i;
        }
      }
      if (release < 0) break;
      active(release) = false;
      continue;
    }
    double alpha = 1.0;
    Eigen::Index blocking = -1;
    for (Eigen::Index a = 0; a < nf; ++a) {
      const Eigen::Index i = free_idx(a);
      if (p(i) < 0.0 && (lower(i) - u(i)) / p(i) < alpha) {
        alpha = (lower(i) - u(i)) / p(i);
        blocking = i;
      } else if (p(i) > 0.0 && (upper(i) - u(i)) / p(i) < alpha) {
        alpha = (upper(i) - u(i)) / p(i);
        blocking = i;
      }
    }
    u += alpha * p;
    if (blocking >= 0) {
      u(blocking) = p(blocking) < 0.0 ? lower(blocking) : upper(blocking);
      active(blocking) = true;
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) u(i) = std::clamp(u(i), lower(i), upper(i));
  out.u = u;
  out.unallocated = tau - s * u;
  out.iterations = it;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (lower(i) < upper(i) && (u(i) <= lower(i) || u(i) >= upper(i))) out.saturated = true;
  }
  return out;
}

}  // namespace holdfast::model
