#include "services/controller/controller_node.h"

#include <spdlog/spdlog.h>

#include <map>

#include "common/config/setup.h"
#include "common/util/json.h"
#include "services/common/messages.h"
#include "services/common/nav_messages.h"

namespace holdfast::service {

namespace {

// Samples of one topic by step, the last few kept.
template <typename V>
class ByStep {
 public:
  void put(long long step, V v) {
    map_[step] = std::move(v);
    while (map_.size() > 16) map_.erase(map_.begin());
  }
  const V* find(long long step) const {
    const auto it = map_.find(step);
    return it == map_.end() ? nullptr : &it->second;
  }
  const V* latest() const { return map_.empty() ? nullptr : &map_.rbegin()->second; }

 private:
  std::map<long long, V> map_;
};

}  // namespace

int runController(const ControllerNodeOptions& o) {
  const std::string name = "holdfast-controller";
  const config::LoadedConfig lc = loadConfigOrExit(name, o.common.config_file);
  const config::Config& c = lc.merged;
  control::ControllerOptions co;
  config::ScenarioSpec sc;
  ops::OperationsSpec ops_spec;
  try {
    co = config::controllerOptions(c);
    // Lockstep: the deadline on the modelled clock, so load cannot change a command.
    co.deadline_clock = o.common.realtime ? control::DeadlineClock::kWall : config::lockstepDeadlineClock(c);
    sc = config::scenario(c, "");
    ops_spec = config::operations(c);
  } catch (const config::ConfigError& e) {
    spdlog::error("{}: {}", name, e.what());
    return 2;
  }
  control::Controller controller(co);
  const int n = controller.thrusters();
  const bool truth = co.feedforward == control::Feedforward::kTruth;

  auto participant = makeParticipant(name, o.common);
  transport::Notifier notifier;
  const std::string qos = controlProfile(o.common);
  using transport::Ordering;
  // The state it acts on is the navigation filter's estimate (issue #11;
  // under sensors "ideal" the truth, passed through by the navigator).
  auto state_in = participant->reader<msg::NavigationState>(transport::topic::kNavigationState, qos, &notifier, Ordering::kStrictStep);
  auto actuator_in = participant->reader<msg::ActuatorCommand>(transport::topic::kActuatorCommand, qos, &notifier, Ordering::kStrictStep);
  auto health_in = participant->reader<msg::AllocatorStatus>(transport::topic::kAllocatorStatus, "lockstep", &notifier, Ordering::kStrictStep);
  auto disturbance_in = participant->reader<msg::Disturbance>(transport::topic::kDisturbance, qos, &notifier, Ordering::kStrictStep);
  auto setpoint_in = participant->reader<msg::Setpoint>(transport::topic::kSetpoint, "setpoint", &notifier, Ordering::kAny);
  auto command_out = participant->writer<msg::ThrustCommand>(transport::topic::kThrustCommand, qos);
  auto status_out = participant->writer<msg::ControllerStatus>(transport::topic::kControllerStatus, "lockstep");

  if (!waitFor(notifier, o.common.ready_timeout_s, [&] {
        return state_in->matchedWriters() >= 1 && command_out->matchedReaders() >= 1 && actuator_in->matchedWriters() >= 1 &&
               health_in->matchedWriters() >= 1 && (!truth || disturbance_in->matchedWriters() >= 1);
      })) {
    spdlog::error("{}: peers not matched within {} s", name, o.common.ready_timeout_s);
    return stopRequested() ? 0 : 1;
  }
  announceReady(name);

  ByStep<ThrustVec> applied;
  ByStep<std::vector<bool>> health;
  ByStep<Vec6> disturbance;
  Vec6 eta_d = sc.setpoint_eta;
  unsigned setpoint_seq = 0;
  Clock::time_point setpoint_arrival = Clock::now();
  bool holding = false;
  long long setpoints_refused = 0;
  long long last_commanded = -2, processed = 0, skipped_states = 0, inputs_missing = 0;
  long long deadline_misses = 0, fallbacks = 0;

  const auto drainInputs = [&] {
    msg::ActuatorCommand a;
    while (actuator_in->take(&a)) applied.put(a.step(), thrustOf(a.thrust(), n));
    msg::AllocatorStatus h;
    while (health_in->take(&h)) {
      std::vector<bool> mask(static_cast<size_t>(n), true);
      for (int i = 0; i < n && i < 16; ++i) mask[static_cast<size_t>(i)] = h.healthy()[static_cast<size_t>(i)];
      health.put(h.step(), std::move(mask));
    }
    msg::Disturbance d;
    while (disturbance_in->take(&d)) disturbance.put(d.step(), vec6(d.tau_e()));
    msg::Setpoint sp;
    Clock::time_point arrived;
    while (setpoint_in->take(&sp, &arrived)) {
      Vec6 want = vec6(sp.eta_d());
      std::string why;
      if (!ops::checkSetpoint(&want, ops_spec, &why)) {
        ++setpoints_refused;
        spdlog::warn("{}: refused setpoint #{} from '{}' on {}: {}", name, sp.sequence_number(), sp.source(),
                     transport::topic::kSetpoint, why);
        continue;
      }
      eta_d = want;
      setpoint_seq = sp.sequence_number();
      setpoint_arrival = arrived;
    }
  };

  while (!stopRequested()) {
    notifier.waitUntil(Clock::now() + std::chrono::milliseconds(100));
    drainInputs();
    // Only the newest state counts: older ones were answered by the
    // allocator's timeout or are simply stale.
    msg::NavigationState s, newest;
    Clock::time_point arrived, newest_arrived;
    bool have = false;
    while (state_in->take(&s, &arrived)) {
      if (have) ++skipped_states;
      newest = s;
      newest_arrived = arrived;
      have = true;
    }
    if (!have) continue;
    const long long k = newest.step();
    const bool continuing = last_commanded == k - 1;
    if (!o.common.realtime) {
      // Lockstep: the previous sample's applied thrust and health, and this
      // sample's disturbance for "truth", before computing: waited for as
      // long as their publishers are alive, never on a clock (docs/sil.md).
      const auto need_applied = [&] { return continuing && !(applied.find(k - 1) && health.find(k - 1)); };
      const auto need_disturbance = [&] { return truth && !disturbance.find(k); };
      const auto waiting = [&] {
        return (need_applied() && actuator_in->hasLiveWriter() && health_in->hasLiveWriter()) ||
               (need_disturbance() && disturbance_in->hasLiveWriter());
      };
      while (waiting() && !stopRequested()) {
        notifier.waitUntil(Clock::now() + std::chrono::milliseconds(20));
        drainInputs();
      }
      if (need_applied() || need_disturbance()) ++inputs_missing;
    }
    if (const auto* h = continuing ? health.find(k - 1) : nullptr; h != nullptr) {
      controller.setHealth(*h);
    } else if (const auto* hl = health.latest(); hl != nullptr) {
      controller.setHealth(*hl);
    }
    control::ControlInput in;
    in.step = k;
    in.time_s = newest.sim_time_s();
    in.x = stateOf(newest);
    in.state_valid = newest.initialised();
    in.eta_d = eta_d;
    if (const auto* d = truth ? disturbance.find(k) : disturbance.latest(); d != nullptr) in.tau_e_inertial = *d;
    if (const auto* u = continuing ? applied.find(k - 1) : nullptr; u != nullptr) {
      in.has_applied = true;
      in.u_applied = *u;
    }
    const control::ControlOutput out = controller.step(in, newest_arrived);
    if (out.status == control::StepStatus::kDeadlineMissed) ++deadline_misses;
    if (out.status != control::StepStatus::kOk) ++fallbacks;

    msg::ThrustCommand cmd;
    cmd.step(k);
    cmd.sim_time_s(newest.sim_time_s());
    cmd.mode(out.mode == control::CommandMode::kThrust ? 0 : 1);
    cmd.thruster_count(static_cast<unsigned char>(n));
    putThrust(cmd.thrust(), out.thrust);
    put(cmd.wrench(), out.wrench);
    cmd.law(code(out.law));
    cmd.status(code(out.status));
    cmd.solve_time_ms(out.solve.solve_time_s * 1e3);
    cmd.state_stamp_ns(newest.state_stamp_ns());
    command_out->write(cmd);
    last_commanded = k;
    ++processed;

    msg::ControllerStatus st;
    st.step(k);
    st.sim_time_s(newest.sim_time_s());
    st.controller(code(controller.kind()));
    st.law(code(out.law));
    st.status(code(out.status));
    st.iterations(out.solve.iterations);
    st.cost(std::isfinite(out.solve.cost) ? out.solve.cost : 0.0);
    st.contraction_margin(std::isfinite(out.contraction_margin) ? out.contraction_margin : 0.0);
    st.lyapunov(out.lyapunov);
    st.solve_time_ms(out.solve.solve_time_s * 1e3);
    st.modelled_solve_ms(out.modelled_solve_s * 1e3);
    st.deadline_misses(deadline_misses);
    st.fallbacks(fallbacks);
    st.dropped_samples(state_in->counters().dropped() + actuator_in->counters().dropped() +
                       health_in->counters().dropped() + disturbance_in->counters().dropped() +
                       setpoint_in->counters().dropped());
    put(st.disturbance_estimate(), out.disturbance_estimate);
    put(st.integral(), out.integral);
    put(st.eta_d(), eta_d);
    // A quiet or vanished operator: hold the last setpoint, keep controlling,
    // and say so (deploy/README.md).
    const double setpoint_age = setpoint_seq == 0 ? 0.0 : std::chrono::duration<double>(Clock::now() - setpoint_arrival).count();
    const bool hold = ops::holdingLastSetpoint(setpoint_seq != 0, setpoint_age, setpoint_in->matchedWriters() > 0,
                                               ops_spec.setpoint_lifetime_s);
    if (hold != holding) {
      holding = hold;
      if (hold) {
        spdlog::info("{}: holding the last setpoint (#{}, {:.1f} s old{})", name, setpoint_seq, setpoint_age,
                     setpoint_in->matchedWriters() > 0 ? "" : ", its publisher is gone");
      } else {
        spdlog::info("{}: setpoint #{} is fresh", name, setpoint_seq);
      }
    }
    st.setpoint_sequence(setpoint_seq);
    st.setpoint_age_s(setpoint_age);
    st.holding_last_setpoint(hold);
    st.detail(std::string(out.detail).substr(0, 95));
    // For replay: the plan this step's solve started from (IDL bound 3200;
    // a longer plan is not recorded and replay cannot start mid-run).
    if (const auto& w = controller.lastWarmStart(); w.size() <= 3200) st.warm_start().assign(w.begin(), w.end());
    status_out->write(st);
  }

  JsonWriter j;
  j.beginObject();
  j.field("processed", processed).field("skipped_states", skipped_states).field("inputs_missing", inputs_missing);
  j.field("deadline_misses", deadline_misses).field("fallbacks", fallbacks).field("setpoints_refused", setpoints_refused);
  j.key("state_in").raw(countersJson(state_in->counters()));
  j.key("actuator_in").raw(countersJson(actuator_in->counters()));
  j.key("health_in").raw(countersJson(health_in->counters()));
  j.key("disturbance_in").raw(countersJson(disturbance_in->counters()));
  j.key("setpoint_in").raw(countersJson(setpoint_in->counters()));
  j.endObject();
  announceStats(name, j.str());
  return 0;
}

}  // namespace holdfast::service
