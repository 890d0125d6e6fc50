#include "services/cli/recorder.h"

namespace holdfast::cli {

using transport::Ordering;

Recorder::Recorder(transport::Participant& p, bool realtime, int thrusters) : n_(thrusters), steps_(thrusters) {
  const std::string qos = realtime ? "realtime" : "logger";
  namespace t = transport::topic;
  const size_t q = 1 << 16;
  state_ = p.reader<msg::VehicleState>(t::kVehicleState, qos, &notifier_, Ordering::kAny, q);
  disturbance_ = p.reader<msg::Disturbance>(t::kDisturbance, qos, &notifier_, Ordering::kAny, q);
  command_ = p.reader<msg::ThrustCommand>(t::kThrustCommand, qos, &notifier_, Ordering::kAny, q);
  actuator_ = p.reader<msg::ActuatorCommand>(t::kActuatorCommand, qos, &notifier_, Ordering::kAny, q);
  status_ = p.reader<msg::ControllerStatus>(t::kControllerStatus, "logger", &notifier_, Ordering::kAny, q);
  health_ = p.reader<msg::AllocatorStatus>(t::kAllocatorStatus, "logger", &notifier_, Ordering::kAny, q);
  navigation_ = p.reader<msg::NavigationState>(t::kNavigationState, qos, &notifier_, Ordering::kAny, q);
  event_ = p.reader<msg::Event>(t::kEvent, "events", &notifier_, Ordering::kAny, q);
}

bool Recorder::matched() const {
  return state_->matchedWriters() > 0 && disturbance_->matchedWriters() > 0 && command_->matchedWriters() > 0 &&
         actuator_->matchedWriters() > 0 && status_->matchedWriters() > 0 && health_->matchedWriters() > 0 &&
         navigation_->matchedWriters() > 0;
}

long long Recorder::drain() {
  msg::VehicleState s;
  while (state_->take(&s)) steps_.add(s);
  msg::Disturbance d;
  while (disturbance_->take(&d)) steps_.add(d);
  msg::ThrustCommand c;
  while (command_->take(&c)) steps_.add(c);
  msg::ActuatorCommand a;
  while (actuator_->take(&a)) steps_.add(a);
  msg::ControllerStatus st;
  while (status_->take(&st)) steps_.add(st);
  msg::AllocatorStatus h;
  while (health_->take(&h)) steps_.add(h);
  msg::NavigationState nv;
  while (navigation_->take(&nv)) steps_.add(nv);
  msg::Event ev;
  while (event_->take(&ev)) events_.push_back({ev.t_s(), ev.kind().to_string(), ev.detail().to_string()});
  return steps_.newestStep();
}

std::string Recorder::lastSteps() const {
  const auto last = [](const auto& m) { return m.empty() ? std::string("none") : std::to_string(m.rbegin()->first); };
  return "vehicle_state " + last(steps_.states()) + ", disturbance " + last(steps_.disturbances()) +
         ", thrust_command " + last(steps_.commands()) + ", actuator_command " + last(steps_.actuators());
}

long long Recorder::dropped() const {
  return state_->counters().dropped() + disturbance_->counters().dropped() + command_->counters().dropped() +
         actuator_->counters().dropped() + status_->counters().dropped() + health_->counters().dropped() +
         navigation_->counters().dropped();
}

}  // namespace holdfast::cli
