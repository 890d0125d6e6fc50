// The simulated vehicle: integrates f (13) with RK4 at an internal step over
// one sample with zero-order-hold thrust and disturbance. The plant's
// parameters carry the scenario's model error (mass_scale, damping_scale);
// the controller's model does not. Pure: step() depends only on its arguments.
#pragma once

#include <functional>

#include "common/model/dynamics.h"
#include "common/model/thruster.h"

namespace holdfast::model {

enum class PlantStatus { kOk, kNonFiniteState, kNonFiniteThrust, kNonFiniteDisturbance,
                         kWrongThrusterCount, kDiverged };
const char* toString(PlantStatus s);

struct PlantOptions {
  double sample_period_s = 0.02;   // mu (4.1)
  double internal_step_s = 0.001;  // RK4 step
};

// The truth at the end of internal step i (1..substeps) of a sample, with
// its derivative under the thrust and disturbance of that step: what
// simulated sensors sample (common/nav/sensors.h).
using SubstepObserver = std::function<void(int i, const State& x, const State& xdot)>;

class Plant {
 public:
  // params: the true vehicle (already scaled for model error); s: allocation matrix.
  Plant(VehicleParams params, AllocMatrix s, PlantOptions options);

  // Advances x over one sample with thrust u (N, one per thruster) and the
  // disturbance tau_e given in the inertial frame. On any non-finite input or
  // result, *next is left untouched and the status says why.
  PlantStatus step(const State& x, const ThrustVec& u, const Vec6& tau_e_inertial,
                   State* next, const SubstepObserver& observe = {}) const;
  // The same with thruster dynamics: ESC commands (µs) held over the sample,
  // and the bank's lagged thrust advanced at every internal step.
  PlantStatus stepEsc(const State& x, ThrusterBank* bank, const ThrustVec& esc_us, const Vec6& tau_e_inertial,
                      State* next, const SubstepObserver& observe = {}) const;

  const VehicleParams& params() const { return params_; }
  const AllocMatrix& allocation() const { return s_; }
  const PlantOptions& options() const { return options_; }
  int substeps() const { return substeps_; }

 private:
  VehicleParams params_;
  AllocMatrix s_;
  PlantOptions options_;
  int substeps_;
};

}  // namespace holdfast::model
