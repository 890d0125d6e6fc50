#include "services/cli/controller_log.h"

#include <utility>

namespace holdfast::cli {

namespace {

// At the map's end without a search: a log's samples come in step order.
template <typename V>
void put(std::map<long long, V>* map, long long k, V&& v) {
  map->insert_or_assign(map->end(), k, std::forward<V>(v));
}

}  // namespace

void ControllerLog::add(const msg::VehicleState& m) {
  put(&states, m.step(), Pose{service::stateOf(m), m.sim_time_s(), true});
}

void ControllerLog::add(const msg::NavigationState& m) {
  put(&navigation, m.step(), Pose{service::stateOf(m), m.sim_time_s(), m.initialised()});
}

void ControllerLog::add(const msg::ThrustCommand& m) {
  put(&commands, m.step(), Command{m.thrust(), m.law(), m.status()});
}

void ControllerLog::add(const msg::ActuatorCommand& m) { put(&actuators, m.step(), std::array<double, 16>(m.thrust())); }

void ControllerLog::add(const msg::AllocatorStatus& m) { put(&healths, m.step(), std::array<bool, 16>(m.healthy())); }

void ControllerLog::add(const msg::ControllerStatus& m) {
  put(&statuses, m.step(),
      Status{m.status(), m.iterations(), m.integral(), m.disturbance_estimate(), m.eta_d(), m.warm_start(),
             m.reference_preview()});
}

void ControllerLog::add(const msg::Disturbance& m) { put(&disturbances, m.step(), std::array<double, 6>(m.tau_e())); }

ControllerLog ControllerLog::of(const service::StepAssembler& steps) {
  ControllerLog c;
  for (const auto& [k, m] : steps.states()) c.add(m);
  for (const auto& [k, m] : steps.navigation()) c.add(m);
  for (const auto& [k, m] : steps.commands()) c.add(m);
  for (const auto& [k, m] : steps.actuators()) c.add(m);
  for (const auto& [k, m] : steps.healths()) c.add(m);
  for (const auto& [k, m] : steps.statuses()) c.add(m);
  for (const auto& [k, m] : steps.disturbances()) c.add(m);
  return c;
}

}  // namespace holdfast::cli
