#include "common/sim/operator.h"

namespace holdfast::sim {

ops::OpsInput opsInputFromNav(double t, const model::Vec6& eta, bool initialised, int health,
                              const std::array<double, nav::kSensorKinds>& age_s,
                              const std::array<double, nav::kSensorKinds>& stale_after_s) {
  ops::OpsInput in;
  in.t_s = t;
  in.eta = eta;
  in.nav_valid = initialised;
  in.nav_healthy = initialised && health == static_cast<int>(nav::NavHealth::kOk);
  const auto stale = [&](nav::SensorKind k) {
    const auto i = static_cast<size_t>(k);
    return age_s[i] < 0.0 || age_s[i] > stale_after_s[i];
  };
  in.nav_lost = health == static_cast<int>(nav::NavHealth::kUnhealthy) ||
                (stale(nav::SensorKind::kDvl) && stale(nav::SensorKind::kFix));
  return in;
}

bool allocationSpans(const model::AllocMatrix& s, const std::vector<bool>& healthy) {
  bool all = true;
  for (bool h : healthy) all = all && h;
  if (all) return true;
  constexpr double kTol = 1e-9;
  return model::analyseAllocation(model::withHealth(s, healthy), kTol).rank >= model::analyseAllocation(s, kTol).rank;
}

void LockstepOperator::events(long long k, std::vector<ops::Event>* events) const {
  for (auto& [t, text] : injectionEvents(injections_, k, dt_)) events->push_back({t, "inject", text});
}

void LockstepOperator::apply(long long k, const ops::OpsInput& in, ops::VehicleOps* ops, std::vector<ops::Event>* events) {
  this->events(k, events);
  ops::Command c;
  c.source = kSource;
  if (estopDue(injections_, k, dt_)) {
    c.kind = ops::CommandKind::kEstop;
    c.sequence = ++sequence_;
    ops->command(c, in);
  }
  if (!opsFaultActive(injections_, OpsFault::kLink, in.t_s)) {
    c.kind = ops::CommandKind::kHeartbeat;
    c.sequence = ++sequence_;
    ops->command(c, in);
  }
}

}  // namespace holdfast::sim
