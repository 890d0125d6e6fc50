// Thrust allocation: tau = S u. S is computed from thruster geometry (paper
// E4: the printed S is singular) or given literally (profile `paper`).
#pragma once

#include <string>
#include <vector>

#include "common/model/types.h"

namespace holdfast::model {

struct ThrusterGeometry {
  std::string name;
  Vec3 position_m = Vec3::Zero();  // body frame
  Vec3 direction = Vec3::UnitX();  // unit vector of positive thrust, body frame
};

// Column i = [d_i; r_i x d_i] (paper E4).
AllocMatrix allocationFromGeometry(const std::vector<ThrusterGeometry>& thrusters);

// Moore-Penrose pseudo-inverse by truncated SVD: singular values below
// rank_tolerance * sigma_max are treated as zero, so a rank-deficient S (the
// paper's, rank 5) gets the minimum-norm least-squares inverse instead of
// S^T (S S^T)^-1 (26), which does not exist for it.
struct AllocationAnalysis {
  int rank = 0;                         // rank of S
  int rank_sst = 0;                     // rank of S S^T (P-5 needs 6)
  std::vector<double> singular_values;  // of S, descending, min(6, n) values
  double condition_number = 0.0;        // sigma_max / sigma_min; inf when rank < 6
  PinvMatrix pinv;                      // S^+ (n x 6)
  double j_plus = 0.0;                  // J+ = ||S^+||_inf (27)
};
AllocationAnalysis analyseAllocation(const AllocMatrix& s, double rank_tolerance);

// Largest |tau_i| one axis can get alone with |u| <= u_max: u_max * sum_j |S_ij|.
Vec6 maxAxisForce(const AllocMatrix& s, double u_max);

// max ||A u||_2 over the box |u_i| <= u_max (a convex maximum: attained at a
// vertex, so the vertices are enumerated; A has at most kMaxThrusters columns).
double maxNormOverBox(const Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxThrusters>& a,
                      double u_max);

// Bounded allocation of a wrench: minimise ||W (S u - tau)||^2 + eps ||u||^2
// subject to lower <= u <= upper, by a primal active-set method (exact, finite,
// no heap allocation). A failed thruster has lower = upper = 0.
struct BoundedAllocation {
  ThrustVec u;
  Vec6 unallocated = Vec6::Zero();  // tau - S u
  bool saturated = false;           // some thruster ended on a bound
  int iterations = 0;
};
BoundedAllocation allocateBounded(const AllocMatrix& s, const Vec6& tau, const ThrustVec& lower,
                                  const ThrustVec& upper, const Vec6& axis_weight = Vec6::Ones(),
                                  double regularization = 1e-9);

// The generalised-force directions S can no longer produce (left singular
// vectors of zero singular values), named by their largest components, e.g.
// "heave 0.98, pitch -0.21"; "" when S has rank 6.
std::string describeLostDirections(const AllocMatrix& s, double rank_tolerance);

// Per axis, the share of it S can still act on: 1 - sum over the lost
// directions v (left singular vectors of zero singular values) of v_i^2.
// All ones when S has rank 6.
Vec6 controllableShare(const AllocMatrix& s, double rank_tolerance);

// S with the columns of failed thrusters zeroed (health[i] == false).
AllocMatrix withHealth(const AllocMatrix& s, const std::vector<bool>& healthy);

}  // namespace holdfast::model
