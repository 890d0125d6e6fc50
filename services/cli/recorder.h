// The supervisor's own view of a SIL run: it subscribes to every topic and
// assembles, step by step, the same records `holdfast sim` produces, so that
// both give the same summary, CSV and plot.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "common/sim/metrics.h"
#include "common/transport/transport.h"
#include "services/common/messages.h"

namespace holdfast::cli {

class Recorder {
 public:
  Recorder(transport::Participant& p, bool realtime, int thrusters);
  // Takes what has arrived; returns the newest state step seen (-1: none).
  long long drain();
  transport::Notifier& notifier() { return notifier_; }
  bool matched() const;  // every topic matched a writer
  // Records for steps [0, total) and the state after the last one.
  std::vector<sim::StepRecord> records(long long total, const model::Vec6& default_setpoint, bool optimizer,
                                       model::State* final_state, bool* have_final) const;
  long long newestStep() const { return newest_; }
  model::State newestState() const;
  long long dropped() const;

 private:
  int n_;
  transport::Notifier notifier_;
  std::unique_ptr<transport::Reader<msg::VehicleState>> state_;
  std::unique_ptr<transport::Reader<msg::Disturbance>> disturbance_;
  std::unique_ptr<transport::Reader<msg::ThrustCommand>> command_;
  std::unique_ptr<transport::Reader<msg::ActuatorCommand>> actuator_;
  std::unique_ptr<transport::Reader<msg::ControllerStatus>> status_;
  std::unique_ptr<transport::Reader<msg::AllocatorStatus>> health_;
  std::map<long long, msg::VehicleState> states_;
  std::map<long long, msg::Disturbance> disturbances_;
  std::map<long long, msg::ThrustCommand> commands_;
  std::map<long long, msg::ActuatorCommand> actuators_;
  std::map<long long, msg::ControllerStatus> statuses_;
  std::map<long long, msg::AllocatorStatus> healths_;
  long long newest_ = -1;
};

}  // namespace holdfast::cli
