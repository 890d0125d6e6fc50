// The environment's generalised force tau_E in the inertial frame (a current
// pushing the vehicle): constant as in the paper, a first-order Gauss-Markov
// process around the mean (seeded, reproducible), or a sinusoid.
#pragma once

#include <cstdint>
#include <string>

#include "common/model/rng.h"
#include "common/model/types.h"

namespace holdfast::model {

struct DisturbanceParams {
  std::string kind = "none";  // none | constant | gauss_markov | sinusoidal
  Vec6 mean = Vec6::Zero();   // N, N m, inertial frame
  Vec6 gm_sigma = Vec6::Zero();       // stationary standard deviation
  double gm_time_constant_s = 1.0;
  Vec6 sin_amplitude = Vec6::Zero();
  double sin_period_s = 1.0;
  std::uint64_t seed = 1;
};

class DisturbanceGenerator {
 public:
  DisturbanceGenerator(DisturbanceParams params, double sample_period_s);
  // tau_E for the next sample (step 0, 1, 2, ...), held over it.
  Vec6 next();
  long long step() const { return step_; }

 private:
  DisturbanceParams p_;
  double dt_;
  long long step_ = 0;
  Vec6 bias_ = Vec6::Zero();
  GaussianRng rng_;
};

}  // namespace holdfast::model
