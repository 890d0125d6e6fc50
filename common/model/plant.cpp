#include "common/model/plant.h"

#include <cmath>
#include <stdexcept>

#include "common/model/integrator.h"

namespace holdfast::model {

const char* toString(PlantStatus s) {
  switch (s) {
    case PlantStatus::kOk: return "OK";
    case PlantStatus::kNonFiniteState: return "NON_FINITE_STATE";
    case PlantStatus::kNonFiniteThrust: return "NON_FINITE_THRUST";
    case PlantStatus::kNonFiniteDisturbance: return "NON_FINITE_DISTURBANCE";
    case PlantStatus::kWrongThrusterCount: return "WRONG_THRUSTER_COUNT";
    case PlantStatus::kDiverged: return "DIVERGED";
  }
  return "UNKNOWN";
}

Plant::Plant(VehicleParams params, AllocMatrix s, PlantOptions options)
    : params_(std::move(params)), s_(std::move(s)), options_(options) {
  if (!(options_.sample_period_s > 0.0) || !(options_.internal_step_s > 0.0)) {
    throw std::invalid_argument("Plant: sample period and internal step must be positive");
  }
  substeps_ = static_cast<int>(std::ceil(options_.sample_period_s / options_.internal_step_s - 1e-9));
  if (substeps_ < 1) substeps_ = 1;
}

PlantStatus Plant::step(const State& x, const ThrustVec& u, const Vec6& tau_e_inertial,
                        State* next, const SubstepObserver& observe) const {
  if (!x.allFinite()) return PlantStatus::kNonFiniteState;
  if (u.size() != s_.cols()) return PlantStatus::kWrongThrusterCount;
  if (!u.allFinite()) return PlantStatus::kNonFiniteThrust;
  if (!tau_e_inertial.allFinite()) return PlantStatus::kNonFiniteDisturbance;
  const Vec6 tau_thrust = s_ * u;  // zero-order hold over the sample
  const double h = options_.sample_period_s / substeps_;
  const auto f = [&](const State& s) -> State {
    const Vec6 eta = s.head<6>();
    return derivative<double>(params_, s, Vec6(tau_thrust + inertialToBody<double>(eta, tau_e_inertial)));
  };
  State xs = x;
  for (int i = 0; i < substeps_; ++i) {
    xs = rk4Step(f, xs, h);
    if (observe) observe(i + 1, xs, f(xs));
  }
  if (!xs.allFinite()) return PlantStatus::kDiverged;
  *next = xs;
  return PlantStatus::kOk;
}

PlantStatus Plant::stepEsc(const State& x, ThrusterBank* bank, const ThrustVec& esc_us, const Vec6& tau_e_inertial,
                           State* next, const SubstepObserver& observe) const {
  if (!x.allFinite()) return PlantStatus::kNonFiniteState;
  if (esc_us.size() != s_.cols() || bank->size() != s_.cols()) return PlantStatus::kWrongThrusterCount;
  if (!esc_us.allFinite()) return PlantStatus::kNonFiniteThrust;
  if (!tau_e_inertial.allFinite()) return PlantStatus::kNonFiniteDisturbance;
  const double h = options_.sample_period_s / substeps_;
  State xs = x;
  for (int i = 0; i < substeps_; ++i) {
    // The thrust of this internal step: the bank's at its start (held over 1 ms).
    const Vec6 tau_thrust = s_ * bank->thrust();
    const auto f = [&](const State& s) -> State {
      const Vec6 eta = s.head<6>();
      return derivative<double>(params_, s, Vec6(tau_thrust + inertialToBody<double>(eta, tau_e_inertial)));
    };
    xs = rk4Step(f, xs, h);
    if (observe) observe(i + 1, xs, f(xs));
    bank->advance(h, esc_us);
  }
  if (!xs.allFinite()) return PlantStatus::kDiverged;
  *next = xs;
  return PlantStatus::kOk;
}

}  // namespace holdfast::model
