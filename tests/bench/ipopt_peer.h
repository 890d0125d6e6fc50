// IPOPT on Holdfast's receding-horizon NLP (issue #14, the peer benchmark):
// the same cost (the state residuals of the RK4 rollout and the effort, no
// penalties), the same dynamics and analytic first derivatives, with the
// thrust box (17) as variable bounds and (18) as hard linear constraints on
// the first move. Used by tests/bench/control_bench.cpp only.
#pragma once

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "common/control/mpc.h"

namespace holdfast::bench {

// IPOPT's options, fixed, and written into bench/results.md with the figures.
extern const char* const kIpoptOptions;

class IpoptPeer {
 public:
  // `options`: Holdfast's MPC options; the peer uses their horizon, weights,
  // terminal cost and prediction, without the penalties.
  IpoptPeer(const model::VehicleParams& model, int thrusters, control::MpcOptions options);
  ~IpoptPeer();

  struct Result {
    bool ok = false;         // IPOPT reported an optimal (or acceptable) point
    std::string status;      // IPOPT's return status
    int iterations = 0;
    double cost = 0.0;       // the common cost at the solution
    std::vector<double> plan;
  };
  // From `start` (stage-major N x n).
  Result solve(const control::MpcInput& in, const std::vector<double>& start);

  // The common cost 1/2 |r|^2 of a plan: what both solvers are scored on.
  double cost(const control::MpcInput& in, const std::vector<double>& plan);
  // The worst violations by a plan, N: of the box by the first move (the one
  // applied) and by the later moves, and of (18) (hard, no back-off).
  struct Violation {
    double box_first = 0.0, box_later = 0.0, contraction = 0.0;
    double worst() const { return std::max({box_first, box_later, contraction}); }
  };
  Violation violation(const control::MpcInput& in, const std::vector<double>& plan);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace holdfast::bench
