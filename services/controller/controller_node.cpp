#include "services/controller/controller_node.h"

#include <spdlog/spdlog.h>

#include <map>
#include <tuple>

#include "common/config/setup.h"
#include "common/sim/operator.h"
#include "common/util/json.h"
#include "services/common/link_messages.h"
#include "services/common/messages.h"
#include "services/common/nav_messages.h"
#include "services/common/stage_times.h"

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
  ops::VehicleOpsSpec vspec;
  std::vector<sim::Injection> injections;
  nav::FilterOptions filter;
  try {
    co = config::controllerOptions(c);
    // Lockstep: the deadline on the modelled clock, so load cannot change a command.
    co.deadline_clock = o.common.realtime ? control::DeadlineClock::kWall : config::lockstepDeadlineClock(c);
    sc = config::scenario(c, "");
    ops_spec = config::operations(c);
    vspec = config::vehicleOps(c);
    if (config::realisticSensors(c)) filter = config::filterOptions(c);
    for (const auto& f : o.injections) injections.push_back(sim::parseInjection(f, static_cast<int>(co.s.cols())));
  } catch (const config::ConfigError& e) {
    spdlog::error("{}: {}", name, e.what());
    return 2;
  }
  // Before the controller: its solver's worker thread must inherit
  // --rt-priority and --cpu (makeParticipant, below, is too late for it).
  applySchedulingOrWarn(name, o.common);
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
  const std::string status_qos = statusProfile(o.common);
  auto health_in = participant->reader<msg::AllocatorStatus>(transport::topic::kAllocatorStatus, status_qos, &notifier, Ordering::kStrictStep);
  // The disturbance is read only to feed it forward ("truth"): a reader that
  // matched late under load would make its counters a wall-clock figure.
  auto disturbance_in =
      truth ? participant->reader<msg::Disturbance>(transport::topic::kDisturbance, qos, &notifier, Ordering::kStrictStep) : nullptr;
  auto setpoint_in = participant->reader<msg::Setpoint>(transport::topic::kSetpoint, "setpoint", &notifier, Ordering::kAny);
  auto operator_in = participant->reader<msg::OperatorCommand>(transport::topic::kOperatorCommand, "operator", &notifier, Ordering::kAny);
  auto vhealth_in = participant->reader<msg::VehicleHealth>(transport::topic::kVehicleHealth, qos, &notifier, Ordering::kStrictStep);
  auto command_out = participant->writer<msg::ThrustCommand>(transport::topic::kThrustCommand, qos);
  auto status_out = participant->writer<msg::ControllerStatus>(transport::topic::kControllerStatus, status_qos);
  auto link_out = participant->writer<msg::LinkControllerStatus>(transport::topic::kControllerStatusLink, "link");
  auto event_out = participant->writer<msg::Event>(transport::topic::kEvent, "events");

  if (!waitFor(notifier, o.common.ready_timeout_s, [&] {
        return state_in->matchedWriters() >= 1 && command_out->matchedReaders() >= 1 && actuator_in->matchedWriters() >= 1 &&
               health_in->matchedWriters() >= 1 && (!truth || disturbance_in->matchedWriters() >= 1);
      })) {
    spdlog::error("{}: peers not matched within {} s", name, o.common.ready_timeout_s);
    return stopRequested() ? 0 : 1;
  }
  awaitTopsideReaders(notifier, o.common, *link_out);
  announceReady(name);

  ByStep<ThrustVec> applied;
  ByStep<std::vector<bool>> health;
  ByStep<Vec6> disturbance;
  ByStep<sim::HealthSample> vhealth;
  struct Heard {
    ops::VehicleMode mode = ops::VehicleMode::kDisarmed;
    ops::FailsafeAction action = ops::FailsafeAction::kNone;
    bool have_setpoint = false;
    Vec6 setpoint = Vec6::Zero();
  };
  ByStep<Heard> heard_mode;
  std::tuple<uint64_t, uint64_t, long long, uint32_t, uint64_t, uint8_t, uint8_t> link_answer{};
  Vec6 eta_d = sc.setpoint_eta;
  unsigned setpoint_seq = 0;
  uint64_t setpoint_epoch = 0;
  const double dt = co.sample_period_s;
  // The vehicle's supervisor: modes, failsafes, guidance (the same code as sim's closed loop).
  ops::VehicleOps vops(vspec, sc.setpoint_eta, dt);
  sim::LockstepOperator lockstep_operator(injections, dt);
  std::vector<msg::OperatorCommand> pending_commands;
  struct PendingSetpoint {
    Vec6 eta;
    ops::Command cmd;
    Clock::time_point arrived;
  };
  std::vector<PendingSetpoint> pending_setpoints;
  msg::OperatorCommand last_command;
  bool have_last_command = false;
  ops::CommandResult last_result;
  long long refusals = 0;
  bool restored = false;
  bool awaiting_first_status = false;  // no allocator status came in the start-up wait (below)
  std::string mode_label = "DISARMED";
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
      const auto mode = h.estop_latched() ? ops::VehicleMode::kEstop : static_cast<ops::VehicleMode>(h.vehicle_mode());
      heard_mode.put(h.step(), {mode, static_cast<ops::FailsafeAction>(h.failsafe_action()), h.have_setpoint(),
                                vec6(h.active_setpoint())});
    }
    msg::Disturbance d;
    while (disturbance_in && disturbance_in->take(&d)) disturbance.put(d.step(), vec6(d.tau_e()));
    msg::VehicleHealth vh;
    while (vhealth_in->take(&vh)) vhealth.put(vh.step(), sim::HealthSample{vh.leak(), vh.battery_v()});
    // Commands and setpoints are applied at the next step, by the supervisor.
    msg::OperatorCommand oc;
    while (operator_in->take(&oc)) pending_commands.push_back(oc);
    msg::Setpoint sp;
    Clock::time_point arrived;
    while (setpoint_in->take(&sp, &arrived)) {
      ops::Command cmd;
      cmd.kind = ops::CommandKind::kSetpoint;
      cmd.source = sp.source();
      cmd.epoch = sp.epoch();
      cmd.sequence = sp.sequence_number();
      pending_setpoints.push_back({vec6(sp.eta_d()), cmd, arrived});
    }
  };
  const auto publishEvents = [&](long long k, std::vector<ops::Event> events) {
    for (const ops::Event& e : events) {
      msg::Event m;
      m.step(k);
      m.t_s(e.t_s);
      m.kind(e.kind.substr(0, 15));
      m.detail(e.detail.substr(0, 159));
      m.vehicle_mode(vops.machine().label().substr(0, 23));
      event_out->write(m);
      if (e.kind == "refusal") {
        spdlog::warn("{}: step {}: refused: {}", name, k, e.detail);
      } else {
        spdlog::info("{}: step {}: {}: {}", name, k, e.kind, e.detail);
      }
    }
  };

  // Issue #14: the step's stages, from its state's stamp (stage_times.h).
  // status_written: its status (and the link's copy) after the command, off
  // the chain's path but on its CPU.
  enum { kNavIn, kWoken, kSolveStart, kSolved, kWritten, kStatusWritten };
  StageTimes stages({"nav_in", "woken", "solve_start", "solved", "written", "status_written"});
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
    stages.markAt(kNavIn, newest_arrived, newest.state_stamp_ns());
    stages.mark(kWoken, newest.state_stamp_ns());
    const bool continuing = last_commanded == k - 1;
    if (!o.common.realtime) {
      // Lockstep: the previous sample's applied thrust and health, and this
      // sample's disturbance for "truth", before computing: waited for as
      // long as their publishers are alive, never on a clock (docs/sil.md).
      const auto need_applied = [&] { return continuing && !(applied.find(k - 1) && health.find(k - 1)); };
      const auto need_disturbance = [&] { return truth && !disturbance.find(k); };
      const auto need_vhealth = [&] { return !vhealth.find(k); };
      const auto waiting = [&] {
        return (need_applied() && actuator_in->hasLiveWriter() && health_in->hasLiveWriter()) ||
               (need_disturbance() && disturbance_in->hasLiveWriter()) || (need_vhealth() && vhealth_in->hasLiveWriter());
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
    // The supervisor: this step's vehicle health (lockstep: waited for above).
    ops::OpsInput oi = sim::opsInputFromNav(newest.sim_time_s(), stateOf(newest).head<6>(), newest.initialised(),
                                            newest.health(), newest.age_s(), filter.stale_after_s);
    oi.nav_age_s = o.common.realtime ? std::chrono::duration<double>(Clock::now() - newest_arrived).count() : 0.0;
    oi.allocation_ok = sim::allocationSpans(co.s, controller.health());
    if (const auto* h = o.common.realtime ? vhealth.latest() : vhealth.find(k); h != nullptr) {
      oi.have_health = true;
      oi.leak = h->leak;
      oi.battery_v = h->battery_v;
    }
    if (!restored) {
      restored = true;
      // The allocator's last status, if it has one (a restart): its
      // transient-local history may arrive a moment after the match. At a
      // first start there is none and nothing is resumed. In real time the
      // allocator publishes at least once a command timeout, so it is waited
      // for even before it matched (discovery under load takes seconds, and
      // a restart that missed an E-stop would auto-arm: seen under CPU hogs).
      // In lockstep the allocator publishes only in answer to a command, so
      // at a first start there is nothing to wait for: only a restart waits.
      const bool realtime = o.common.realtime;
      const auto until = Clock::now() + std::chrono::milliseconds(realtime ? 3000 : 500);
      while (heard_mode.latest() == nullptr && (realtime || (o.restarted && health_in->matchedWriters() > 0)) &&
             Clock::now() < until &&
             !stopRequested()) {
        notifier.waitUntil(std::min(until, Clock::now() + std::chrono::milliseconds(20)));
        drainInputs();
      }
      if (realtime && heard_mode.latest() == nullptr) {
        spdlog::warn("{}: no allocator status within 3 s: starting in the configured mode", name);
      }
      // Real time, or a lockstep restart: its first status, when it comes,
      // may still say E-stop (below). Not at a lockstep first start: there
      // the controller's own operator schedule decides, step for step.
      awaiting_first_status = heard_mode.latest() == nullptr && (realtime || o.restarted);
      // A restarted controller resumes the mode the allocator last heard
      // (an E-stop stays latched across a restart), not the configured one.
      if (const auto* m = heard_mode.latest(); m != nullptr && m->mode != ops::VehicleMode::kDisarmed) {
        vops.restore(m->mode, m->action, oi.eta);
        spdlog::warn("{}: resuming vehicle mode {} from the allocator's status", name, ops::modeLabel(m->mode, m->action));
      }
      // ...and the setpoint that was in use, unless the setpoint topic's
      // history (a live publisher) has already given one.
      if (const auto* m = heard_mode.latest(); m != nullptr && m->have_setpoint && pending_setpoints.empty()) {
        Vec6 sp = m->setpoint;
        std::string why;
        if (ops::checkSetpoint(&sp, ops_spec, &why)) {
          vops.restoreSetpoint(sp);
          spdlog::warn("{}: resuming the setpoint in use ({:.2f}, {:.2f}, {:.2f} m) from the allocator's status", name, sp(0),
                       sp(1), sp(2));
        }
      }
    }
    if (awaiting_first_status && heard_mode.latest() != nullptr) {
      // The allocator's status came after the wait (its history late under
      // load), so this controller started in its configured mode; an E-stop
      // latched there is taken up now (the allocator's latch kept thrust at
      // zero all the while): VehicleOps::lateAllocatorStatus.
      awaiting_first_status = false;
      if (vops.lateAllocatorStatus(heard_mode.latest()->mode, oi)) {
        spdlog::warn("{}: the allocator's first status, after the start-up wait, has the E-stop latched: ESTOP", name);
      }
    }
    std::vector<ops::Event> events;
    if (o.common.realtime) {
      lockstep_operator.events(k, &events);
    } else {
      lockstep_operator.apply(k, oi, &vops, &events);
    }
    for (const msg::OperatorCommand& pc : pending_commands) {
      ops::Command cmd;
      cmd.kind = static_cast<ops::CommandKind>(pc.kind());
      cmd.source = pc.source();
      cmd.epoch = pc.epoch();
      cmd.sequence = pc.sequence_number();
      const ops::CommandResult r = vops.command(cmd, oi);
      if (cmd.kind == ops::CommandKind::kHeartbeat) continue;
      last_command = pc;
      have_last_command = true;
      last_result = r;
      if (!r.applied) ++refusals;
    }
    pending_commands.clear();
    for (const PendingSetpoint& ps : pending_setpoints) {
      const ops::CommandResult r = vops.setpoint(ps.eta, ps.cmd, oi.t_s);
      if (!r.applied) {
        ++setpoints_refused;
        ++refusals;
        continue;
      }
      setpoint_seq = static_cast<unsigned>(ps.cmd.sequence);
      setpoint_epoch = ps.cmd.epoch;
      setpoint_arrival = ps.arrived;
    }
    pending_setpoints.clear();
    const ops::OpsOutput oo = vops.step(oi);
    for (auto& e : vops.takeEvents()) events.push_back(std::move(e));
    publishEvents(k, std::move(events));
    eta_d = vops.activeSetpoint();
    mode_label = oo.label;

    control::ControlInput in;
    in.step = k;
    in.time_s = newest.sim_time_s();
    in.x = stateOf(newest);
    in.state_valid = newest.initialised();
    in.eta_d = oo.eta_ref;
    in.thrust_allowed = oo.thrust_allowed;
    in.eta_preview.clear();
    if (vspec.reference.enabled && control::usesOptimizer(co.kind) && oo.thrust_allowed) {
      vops.preview(co.mpc.horizon + 1, &in.eta_preview);
    }
    if (const auto* d = disturbance.find(k); d != nullptr) in.tau_e_inertial = *d;
    if (const auto* u = continuing ? applied.find(k - 1) : nullptr; u != nullptr) {
      in.has_applied = true;
      in.u_applied = *u;
    }
    stages.mark(kSolveStart, newest.state_stamp_ns());
    const control::ControlOutput out = controller.step(in, newest_arrived);
    stages.mark(kSolved, newest.state_stamp_ns());
    if (out.status == control::StepStatus::kDeadlineMissed) ++deadline_misses;
    if (out.status != control::StepStatus::kOk && out.status != control::StepStatus::kNeutral &&
        out.status != control::StepStatus::kNoNavigation) {
      ++fallbacks;
    }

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
    cmd.vehicle_mode(static_cast<uint8_t>(oo.mode));
    cmd.failsafe_action(static_cast<uint8_t>(oo.action));
    cmd.thrust_allowed(oo.thrust_allowed);
    put(cmd.active_setpoint(), vops.activeSetpoint());
    command_out->write(cmd);
    stages.mark(kWritten, newest.state_stamp_ns());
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
                       health_in->counters().dropped() + (disturbance_in ? disturbance_in->counters().dropped() : 0) +
                       setpoint_in->counters().dropped());
    put(st.disturbance_estimate(), out.disturbance_estimate);
    put(st.integral(), out.integral);
    put(st.eta_d(), oo.eta_ref);
    put(st.target(), oo.target);
    st.vehicle_mode(static_cast<uint8_t>(oo.mode));
    st.failsafe_action(static_cast<uint8_t>(oo.action));
    st.vehicle_mode_label(oo.label.substr(0, 23));
    std::string active;
    for (int t = 0; t < ops::kTriggerCount; ++t) {
      if (vops.machine().triggerActive(static_cast<ops::Trigger>(t))) {
        active += std::string(active.empty() ? "" : ",") + ops::triggerName(static_cast<ops::Trigger>(t));
      }
    }
    st.failsafes_active(active.substr(0, 47));
    st.setpoint_epoch(setpoint_epoch);
    if (have_last_command) {
      st.command_source(last_command.source());
      st.command_epoch(last_command.epoch());
      st.command_sequence(last_command.sequence_number());
      st.command_kind(last_command.kind());
      st.command_applied(last_result.applied);
    }
    const ops::CommandResult& lr = vops.lastRefusal();
    st.refusal_code(lr.refusal == ops::Refusal::kNone ? "" : ops::refusalName(lr.refusal));
    st.refusal_field(lr.field.substr(0, 23));
    st.refusal_reason(lr.reason.substr(0, 95));
    st.refusals(refusals);
    // For replay: the reference over the horizon the MPC was given (guidance).
    st.reference_preview().clear();
    if (in.eta_preview.size() * 6 <= 1536) {
      for (const Vec6& r : in.eta_preview) st.reference_preview().insert(st.reference_preview().end(), r.data(), r.data() + 6);
    }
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
    // The link's copy (issue #13): at the telemetry rate, and at once when a
    // command or a setpoint has been answered or the mode changed, so that
    // an echo does not wait for the next telemetry period.
    const auto answer = std::make_tuple(st.command_sequence(), st.command_epoch(), st.refusals(), st.setpoint_sequence(),
                                        st.setpoint_epoch(), st.vehicle_mode(), st.failsafe_action());
    if (ops::isTelemetryStep(k, dt, ops_spec.link_status_rate_hz) || answer != link_answer) {
      link_out->write(linkStatusOf(st));
      link_answer = answer;
    }
    stages.mark(kStatusWritten, newest.state_stamp_ns());
  }

  JsonWriter j;
  j.beginObject();
  j.field("processed", processed).field("skipped_states", skipped_states).field("inputs_missing", inputs_missing);
  j.field("deadline_misses", deadline_misses).field("fallbacks", fallbacks).field("setpoints_refused", setpoints_refused);
  j.field("refusals", refusals).field("vehicle_mode_final", mode_label);
  j.key("state_in").raw(countersJson(state_in->counters()));
  j.key("actuator_in").raw(countersJson(actuator_in->counters()));
  j.key("health_in").raw(countersJson(health_in->counters()));
  if (disturbance_in) j.key("disturbance_in").raw(countersJson(disturbance_in->counters()));
  j.key("setpoint_in").raw(countersJson(setpoint_in->counters()));
  j.key("stages").raw(stages.json());
  j.endObject();
  announceStats(name, j.str(), *participant);
  return 0;
}

}  // namespace holdfast::service
