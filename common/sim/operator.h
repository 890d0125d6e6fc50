// What the vehicle's supervisor (ops::VehicleOps) is given in every loop
// that runs the controller, and the simulated operator of lockstep runs.
//
// In lockstep (sim, lockstep sil, replay) the operator link is simulated like
// the sensors are: a heartbeat every period unless --inject link cuts it, and
// --inject estop's E-stop at its step. Over DDS those would arrive at a step
// that depends on the machine's load; simulated, the same config and seed
// give the same modes. In real time the sil supervisor sends real heartbeats
// and commands over rt/holdfast/operator_command (docs/operations.md).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "common/model/allocation.h"
#include "common/nav/eskf.h"
#include "common/ops/vehicle_ops.h"
#include "common/sim/inject.h"

namespace holdfast::sim {

// A navigation estimate as the supervisor sees it: valid, healthy (OK),
// lost (UNHEALTHY, or no position aiding: the DVL and the fix both stale by
// the filter's own limits).
ops::OpsInput opsInputFromNav(double t, const model::Vec6& eta, bool initialised, int health,
                              const std::array<double, nav::kSensorKinds>& age_s,
                              const std::array<double, nav::kSensorKinds>& stale_after_s);

// The arming check "thrusters": the working thrusters still span every
// axis the full set does (the rank is not lower than with all of them).
bool allocationSpans(const model::AllocMatrix& s, const std::vector<bool>& healthy);

class LockstepOperator {
 public:
  LockstepOperator(std::vector<Injection> injections, double dt) : injections_(std::move(injections)), dt_(dt) {}
  // The period's heartbeat (unless the link is cut) and E-stop, applied to
  // ops; the "inject" events of the step appended to events.
  void apply(long long k, const ops::OpsInput& in, ops::VehicleOps* ops, std::vector<ops::Event>* events);
  // Only the events (real time: the supervisor sends the commands itself).
  void events(long long k, std::vector<ops::Event>* events) const;

  static constexpr const char* kSource = "sil-operator";

 private:
  std::vector<Injection> injections_;
  double dt_;
  uint64_t sequence_ = 0;
};

}  // namespace holdfast::sim
