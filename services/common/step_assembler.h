// Assembles per-step records (the same as `holdfast sim` produces) from the
// topics' samples, whether they come from DDS (the SIL's recorder) or from a
// log (`holdfast log plot`, replay).
#pragma once

#include <map>
#include <utility>

#include "common/sim/metrics.h"
#include "services/common/messages.h"
#include "services/common/nav_messages.h"

namespace holdfast::service {

class StepAssembler {
 public:
  explicit StepAssembler(int thrusters) : n_(thrusters) {}
  void add(const msg::VehicleState& m);
  void add(const msg::Disturbance& m) { disturbances_[m.step()] = m; }
  void add(const msg::ThrustCommand& m) { commands_[m.step()] = m; }
  void add(const msg::ActuatorCommand& m) { actuators_[m.step()] = m; }
  void add(const msg::ControllerStatus& m) { statuses_[m.step()] = m; }
  void add(const msg::AllocatorStatus& m) { healths_[m.step()] = m; }
  void add(const msg::Setpoint&) {}
  void add(const msg::NavigationState& m) { navigation_[m.step()] = m; }
  // The same, moved in, hinted at the end: a log's samples come in step
  // order, so each is put in at the map's end without a search (issue #14).
  void add(msg::VehicleState&& m);
  void add(msg::Disturbance&& m) { put(&disturbances_, std::move(m)); }
  void add(msg::ThrustCommand&& m) { put(&commands_, std::move(m)); }
  void add(msg::ActuatorCommand&& m) { put(&actuators_, std::move(m)); }
  void add(msg::ControllerStatus&& m) { put(&statuses_, std::move(m)); }
  void add(msg::AllocatorStatus&& m) { put(&healths_, std::move(m)); }
  void add(msg::NavigationState&& m) { put(&navigation_, std::move(m)); }

  // Records for steps [0, total) (total < 0: up to the newest state) and the
  // state after the last one. Where no actuator command was recorded for a
  // step, the thrust applied is the last one (the plant holds it).
  std::vector<sim::StepRecord> records(long long total, const model::Vec6& default_setpoint, bool optimizer,
                                       model::State* final_state, bool* have_final) const;
  long long newestStep() const { return newest_; }
  model::State newestState() const;
  int thrusters() const { return n_; }
  void setThrusters(int n) { n_ = n; }

  const std::map<long long, msg::VehicleState>& states() const { return states_; }
  const std::map<long long, msg::Disturbance>& disturbances() const { return disturbances_; }
  const std::map<long long, msg::ThrustCommand>& commands() const { return commands_; }
  const std::map<long long, msg::ActuatorCommand>& actuators() const { return actuators_; }
  const std::map<long long, msg::ControllerStatus>& statuses() const { return statuses_; }
  const std::map<long long, msg::AllocatorStatus>& healths() const { return healths_; }
  const std::map<long long, msg::NavigationState>& navigation() const { return navigation_; }

 private:
  template <typename M>
  static void put(std::map<long long, M>* map, M&& m) {
    const long long k = m.step();
    map->insert_or_assign(map->end(), k, std::move(m));
  }
  int n_;
  std::map<long long, msg::VehicleState> states_;
  std::map<long long, msg::Disturbance> disturbances_;
  std::map<long long, msg::ThrustCommand> commands_;
  std::map<long long, msg::ActuatorCommand> actuators_;
  std::map<long long, msg::ControllerStatus> statuses_;
  std::map<long long, msg::AllocatorStatus> healths_;
  std::map<long long, msg::NavigationState> navigation_;
  long long newest_ = -1;
};

}  // namespace holdfast::service
