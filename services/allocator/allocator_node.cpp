#include "services/allocator/allocator_node.h"

#include <spdlog/spdlog.h>

#include <array>
#include <cmath>
#include <cstdlib>

#include "common/config/setup.h"
#include "common/control/allocator.h"
#include "common/sim/closed_loop.h"
#include "common/model/allocation.h"
#include "common/ops/vehicle_mode.h"
#include "common/util/json.h"
#include "services/common/link_messages.h"
#include "services/common/messages.h"
#include "services/common/nav_messages.h"
#include "services/common/stage_times.h"

namespace holdfast::service {

int runAllocator(const AllocatorNodeOptions& o) {
  const std::string name = "holdfast-allocator";
  const config::LoadedConfig lc = loadConfigOrExit(name, o.common.config_file);
  const config::Actuators act = config::actuators(lc.merged);
  const double dt = lc.merged.control().sample_period_s();
  std::vector<sim::Injection> injections;
  try {
    for (const auto& f : o.failures) injections.push_back(sim::parseThrusterFailureFlag(f, act.count()));
    for (const auto& f : o.injections) injections.push_back(sim::parseInjection(f, act.count()));
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), e.what());
    return 2;
  }
  const double timeout = o.timeout_s > 0 ? o.timeout_s : act.command_timeout_s;
  control::Allocator allocator(config::allocatorOptions(lc.merged));
  const int n = act.count();

  auto participant = makeParticipant(name, o.common);
  transport::Notifier notifier;
  const std::string qos = controlProfile(o.common);
  using transport::Ordering;
  auto command_in = participant->reader<msg::ThrustCommand>(transport::topic::kThrustCommand, qos, &notifier, Ordering::kStrictStep);
  // Step numbering: the steps the controller answers (the navigator's).
  auto state_in = participant->reader<msg::NavigationState>(transport::topic::kNavigationState, qos, &notifier, Ordering::kStrictStep);
  // Issue #12: an E-stop reaches the allocator directly too, so that neutral
  // output does not depend on the controller being alive.
  auto operator_in = participant->reader<msg::OperatorCommand>(transport::topic::kOperatorCommand, "operator", &notifier, Ordering::kAny);
  auto actuator_out = participant->writer<msg::ActuatorCommand>(transport::topic::kActuatorCommand, qos);
  auto status_out = participant->writer<msg::AllocatorStatus>(transport::topic::kAllocatorStatus, statusProfile(o.common));
  // Issue #13: the link's copy, at the telemetry rate and when the mode or
  // the E-stop latch changes.
  auto link_out = participant->writer<msg::LinkAllocatorStatus>(transport::topic::kAllocatorStatusLink, "link");
  const double telemetry_hz = config::operations(lc.merged).link_status_rate_hz;
  std::pair<uint8_t, bool> link_mode{255, false};
  if (!waitFor(notifier, o.common.ready_timeout_s, [&] {
        return command_in->matchedWriters() >= 1 && state_in->matchedWriters() >= 1 && actuator_out->matchedReaders() >= 1;
      })) {
    spdlog::error("{}: peers not matched within {} s", name, o.common.ready_timeout_s);
    return stopRequested() ? 0 : 1;
  }
  awaitTopsideReaders(notifier, o.common, *link_out);
  announceReady(name);

  const bool lockstep = !o.common.realtime;
  control::CommandWatchdog watchdog(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout)),
                                    static_cast<int>(std::llround(timeout / dt)), lockstep);
  Clock::time_point last_command = Clock::now();
  long long timeouts = 0, holds = 0, commands = 0;
  bool outage_logged = false;  // one warning per outage, not one per step
  int rank = 6;
  std::string lost;
  uint8_t heard_mode = 0, heard_action = 0;  // ops::VehicleMode, FailsafeAction of the last command
  bool estop_latched = false;
  bool have_setpoint = false;
  std::array<double, 6> active_setpoint{};
  long long neutral = 0;
  // Issue #14: the step's stages, from its state's stamp (stage_times.h).
  // status_written: its status (and the link's copy) after the command, off
  // the chain's path but on its CPU.
  enum { kCommandIn, kWoken, kWritten, kStatusWritten };
  StageTimes stages({"command_in", "woken", "written", "status_written"});
  const auto publish = [&](long long step, const control::ActuatorOutput& out, long long stamp) {
    // Failures scheduled up to this step take effect now; the controller hears
    // of them in this step's status and drops the column from its model.
    msg::ActuatorCommand a;
    a.step(step);
    a.sim_time_s(static_cast<double>(step) * dt);
    a.thruster_count(static_cast<unsigned char>(n));
    putThrust(a.thrust(), out.u);
    for (int i = 0; i < n && i < 16; ++i) a.saturated()[static_cast<size_t>(i)] = out.saturated[static_cast<size_t>(i)];
    a.timed_out(out.timed_out);
    a.thrust_model(act.t200() ? 1 : 0);
    a.esc_us().fill(0.0);
    for (int i = 0; i < n && i < 16 && i < out.esc_us.size(); ++i) a.esc_us()[static_cast<size_t>(i)] = out.esc_us(i);
    a.state_stamp_ns(stamp);
    actuator_out->write(a);
    stages.mark(kWritten, stamp);
    msg::AllocatorStatus st;
    st.step(step);
    st.sim_time_s(static_cast<double>(step) * dt);
    st.thruster_count(static_cast<unsigned char>(n));
    for (int i = 0; i < n && i < 16; ++i) st.healthy()[static_cast<size_t>(i)] = allocator.health()[static_cast<size_t>(i)];
    putThrust(st.thrust(), out.u);
    for (int i = 0; i < n && i < 16; ++i) st.saturated()[static_cast<size_t>(i)] = out.saturated[static_cast<size_t>(i)];
    put(st.unallocated(), out.unallocated);
    st.command_age_s(commands == 0 ? 0.0 : std::chrono::duration<double>(Clock::now() - last_command).count());
    st.timeouts(timeouts);
    st.rank(rank);
    st.lost_dof(lost.substr(0, 95));
    st.vehicle_mode(heard_mode);
    st.failsafe_action(heard_action);
    st.estop_latched(estop_latched);
    st.have_setpoint(have_setpoint);
    st.active_setpoint(active_setpoint);
    status_out->write(st);
    if (ops::isTelemetryStep(step, dt, telemetry_hz) || link_mode != std::make_pair(heard_mode, estop_latched)) {
      link_out->write(linkStatusOf(st));
      link_mode = {heard_mode, estop_latched};
    }
    stages.mark(kStatusWritten, stamp);
    watchdog.answered(step);
  };
  const auto applyFailures = [&](long long step) {
    const std::vector<bool> before = allocator.health();
    const bool changed = sim::applyThrusterInjections(injections, step, dt, &allocator);
    for (size_t i = 0; i < before.size(); ++i) {
      if (before[i] != allocator.health()[i]) {
        spdlog::warn("{}: thruster {} ({}) {} at step {}", name, i, act.names[i], before[i] ? "failed" : "is back", step);
      }
    }
    if (changed) {
      const model::AllocMatrix sh = model::withHealth(act.allocation, allocator.health());
      rank = model::analyseAllocation(sh, act.rank_tolerance).rank;
      lost = model::describeLostDirections(sh, act.rank_tolerance);
      if (rank < 6) spdlog::warn("{}: allocation rank {}: lost {}", name, rank, lost);
    }
  };

  // Run where a sample is delivered (Notifier::setInline): a command is
  // allocated and written on the receive thread that brought it, without
  // waking this loop (issue #14); the loop still looks every 5 ms, for the
  // watchdog. Nothing in it waits.
  const auto body = [&] {
    msg::NavigationState s;
    Clock::time_point arrived;
    while (state_in->take(&s, &arrived)) watchdog.onState(s.step(), arrived);
    msg::OperatorCommand oc;
    while (operator_in->take(&oc)) {
      if (oc.kind() == static_cast<uint8_t>(ops::CommandKind::kEstop) && !estop_latched) {
        estop_latched = true;
        spdlog::warn("{}: E-stop from '{}': neutral output, latched until a reset", name, oc.source());
      } else if (oc.kind() == static_cast<uint8_t>(ops::CommandKind::kReset) && estop_latched) {
        // The controller decides whether the reset is accepted; its commands
        // say ESTOP for as long as it is not.
        estop_latched = false;
        spdlog::info("{}: reset from '{}': the controller's mode governs again", name, oc.source());
      }
    }
    msg::ThrustCommand cmd;
    Clock::time_point cmd_arrived;
    while (command_in->take(&cmd, &cmd_arrived)) {
      stages.markAt(kCommandIn, cmd_arrived, cmd.state_stamp_ns());
      stages.mark(kWoken, cmd.state_stamp_ns());
      if (cmd.step() <= watchdog.lastAnswered()) {
        // That step was already answered by a timeout, but the controller is
        // back: the next step waits for its command again.
        watchdog.onCommand(cmd.step(), Clock::now());
        continue;
      }
      if (lockstep && cmd.step() < watchdog.newestState()) {
        // History a restarted allocator received (transient-local readers):
        // the plant waits for the newest state's command, never an older one.
        continue;
      }
      if (cmd.thruster_count() != n) {
        spdlog::error("{}: command for {} thrusters, this vehicle has {}: ignored", name, cmd.thruster_count(), n);
        continue;
      }
      applyFailures(cmd.step());
      const control::CommandMode mode = cmd.mode() == 1 ? control::CommandMode::kWrench : control::CommandMode::kThrust;
      // The mode is enforced here again: thrust only when the command's mode
      // allows it (ARMED, or a failsafe that needs thrust) and no E-stop is latched.
      heard_mode = cmd.vehicle_mode();
      heard_action = cmd.failsafe_action();
      have_setpoint = true;
      active_setpoint = cmd.active_setpoint();
      const bool allowed = cmd.thrust_allowed() && !estop_latched &&
                           (heard_mode == static_cast<uint8_t>(ops::VehicleMode::kArmed) ||
                            heard_mode == static_cast<uint8_t>(ops::VehicleMode::kFailsafe));
      if (!allowed) ++neutral;
      const control::ActuatorOutput out =
          allowed ? allocator.apply(mode, thrustOf(cmd.thrust(), n), vec6(cmd.wrench())) : allocator.neutral();
      last_command = Clock::now();
      watchdog.onCommand(cmd.step(), last_command);
      if (outage_logged) spdlog::info("{}: commands again from step {}", name, cmd.step());
      outage_logged = false;
      ++commands;
      publish(cmd.step(), out, cmd.state_stamp_ns());
    }
    // No fresh command: in real time zero thrust one timeout after the last
    // (the plant holds the last meanwhile); in lockstep, with the controller
    // gone, the last command held for the timeout's periods, then zero.
    long long step = -1;
    switch (watchdog.due(Clock::now(), command_in->hasLiveWriter(), &step)) {
      case control::CommandWatchdog::Action::kWait:
        break;
      case control::CommandWatchdog::Action::kHold:
        applyFailures(step);
        ++holds;
        publish(step, estop_latched ? allocator.neutral() : allocator.hold(), 0);
        break;
      case control::CommandWatchdog::Action::kZero:
        applyFailures(step);
        ++timeouts;
        publish(step, allocator.timeout(), 0);
        if (outage_logged) break;
        outage_logged = true;
        if (lockstep) {
          spdlog::warn("{}: the controller is gone: step {} is the {}th without a command: zero thrust until it is back",
                       name, step, watchdog.timeoutSteps());
        } else {
          spdlog::warn("{}: no fresh command within {:.0f} ms: zero thrust from step {} until one arrives", name,
                       timeout * 1e3, step);
        }
        break;
    }
  };
  notifier.setInline(body);
  while (!stopRequested()) {
    notifier.waitUntil(Clock::now() + std::chrono::milliseconds(5));
    notifier.runInlineFromLoop();
  }
  notifier.setInline({});  // before the body's state goes
  JsonWriter j;
  j.beginObject();
  j.field("commands", commands).field("neutral", neutral).field("estop_latched", estop_latched);
  j.field("timeouts", timeouts).field("holds", holds).field("rank", rank).field("lost_dof", lost);
  j.key("command_in").raw(countersJson(command_in->counters()));
  j.key("state_in").raw(countersJson(state_in->counters()));
  j.key("stages").raw(stages.json());
  j.endObject();
  announceStats(name, j.str(), *participant);
  return 0;
}

}  // namespace holdfast::service
