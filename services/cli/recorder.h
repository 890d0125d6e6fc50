// The supervisor's own view of a SIL run: it subscribes to every topic and
// assembles, step by step, the same records `holdfast sim` produces, so that
// both give the same summary, CSV and plot.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "common/sim/metrics.h"
#include "common/transport/transport.h"
#include "services/common/messages.h"
#include "services/common/step_assembler.h"

namespace holdfast::cli {

class Recorder {
 public:
  Recorder(transport::Participant& p, bool realtime, int thrusters);
  // Takes what has arrived; returns the newest state step seen (-1: none).
  long long drain();
  transport::Notifier& notifier() { return notifier_; }
  bool matched() const;  // every topic matched a writer
  const service::StepAssembler& steps() const { return steps_; }
  long long newestStep() const { return steps_.newestStep(); }
  model::State newestState() const { return steps_.newestState(); }
  long long dropped() const;
  // The newest step seen on each lockstep topic, for a stalled run's message:
  // "vehicle_state 812, disturbance 812, thrust_command 811, actuator_command 811".
  std::string lastSteps() const;
  // Issue #12: the events the controller published, in order.
  const std::vector<ops::Event>& events() const { return events_; }

 private:
  int n_;
  transport::Notifier notifier_;
  std::unique_ptr<transport::Reader<msg::VehicleState>> state_;
  std::unique_ptr<transport::Reader<msg::Disturbance>> disturbance_;
  std::unique_ptr<transport::Reader<msg::ThrustCommand>> command_;
  std::unique_ptr<transport::Reader<msg::ActuatorCommand>> actuator_;
  std::unique_ptr<transport::Reader<msg::ControllerStatus>> status_;
  std::unique_ptr<transport::Reader<msg::AllocatorStatus>> health_;
  std::unique_ptr<transport::Reader<msg::NavigationState>> navigation_;
  std::unique_ptr<transport::Reader<msg::Event>> event_;
  std::vector<ops::Event> events_;
  service::StepAssembler steps_;
};

}  // namespace holdfast::cli
