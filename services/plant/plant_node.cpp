#include "services/plant/plant_node.h"

#include <spdlog/spdlog.h>

#include <atomic>
#include <map>
#include <thread>

#include "common/config/setup.h"
#include "common/sim/closed_loop.h"
#include "services/common/nav_messages.h"
#include "common/sim/metrics.h"
#include "common/util/json.h"
#include "services/common/stage_times.h"

namespace holdfast::service {

int PlantNode::run() {
  const std::string name = "holdfast-plant";
  const config::LoadedConfig lc = loadConfigOrExit(name, o_.common.config_file);
  const config::Config& c = lc.merged;
  const config::ScenarioSpec sc = config::scenario(c, "");
  const config::Actuators act = config::actuators(c);
  const double dt = c.control().sample_period_s();
  const model::Plant plant(config::plantVehicle(c, sc), act.allocation, {dt, c.plant().internal_step_s()});
  const long long total = std::llround(sc.duration_s / dt);
  // Issue #11: the vehicle's sensors and thrusters.
  std::unique_ptr<nav::SensorSimulator> sensors;
  std::vector<sim::Injection> injections;
  try {
    if (config::realisticSensors(c)) sensors = std::make_unique<nav::SensorSimulator>(config::sensorSuite(c), c.plant().internal_step_s());
    for (const auto& f : o_.injections) {
      const sim::Injection in = sim::parseInjection(f, act.count());
      if (!in.thruster) injections.push_back(in);
    }
  } catch (const config::ConfigError& e) {
    spdlog::error("{}: {}", name, e.what());
    return 2;
  }
  model::ThrusterBank bank(act.esc);
  // Issue #14: the step's stages, from its state's stamp (stage_times.h).
  // trigger_written: the sample that starts the control chain is out (the
  // sync marker; under sensors "ideal" the state); samples_written: all of
  // the step's samples.
  enum { kTrigger, kWritten, kDisturbanceIn, kActuatorIn, kWoken, kStepped, kPeriod };
  StageTimes stages({"trigger_written", "samples_written", "disturbance_in", "actuator_in", "woken", "stepped", "step_period"});
  long long previous_stamp = 0;

  auto participant = makeParticipant(name, o_.common);
  transport::Notifier notifier;
  const std::string qos = controlProfile(o_.common);
  auto state_out = participant->writer<msg::VehicleState>(transport::topic::kVehicleState, qos);
  // The decimated copy for the topside link (deploy/README.md).
  auto telemetry_out = participant->writer<msg::VehicleState>(transport::topic::kVehicleStateTelemetry, "telemetry");
  // Issue #12: the simulated leak sensor and battery (--inject leak, battery).
  auto health_out = participant->writer<msg::VehicleHealth>(transport::topic::kVehicleHealth, qos);
  const double telemetry_hz = config::operations(c).telemetry_rate_hz;
  auto actuator_in = participant->reader<msg::ActuatorCommand>(transport::topic::kActuatorCommand, qos, &notifier,
                                                               transport::Ordering::kStrictStep);
  auto disturbance_in = participant->reader<msg::Disturbance>(transport::topic::kDisturbance, qos, &notifier,
                                                              transport::Ordering::kStrictStep);
  namespace t = transport::topic;
  std::unique_ptr<transport::Writer<msg::Imu>> imu_out;
  std::unique_ptr<transport::Writer<msg::Attitude>> attitude_out;
  std::unique_ptr<transport::Writer<msg::Depth>> depth_out;
  std::unique_ptr<transport::Writer<msg::Dvl>> dvl_out;
  std::unique_ptr<transport::Writer<msg::PositionFix>> fix_out;
  std::unique_ptr<transport::Writer<msg::SensorSync>> sync_out;
  if (sensors) {
    imu_out = participant->writer<msg::Imu>(t::kImu, "sensors");
    attitude_out = participant->writer<msg::Attitude>(t::kAttitude, "sensors");
    depth_out = participant->writer<msg::Depth>(t::kDepth, "sensors");
    dvl_out = participant->writer<msg::Dvl>(t::kDvl, "sensors");
    fix_out = participant->writer<msg::PositionFix>(t::kPositionFix, "sensors");
    sync_out = participant->writer<msg::SensorSync>(t::kSensorSync, qos);
  }
  if (!waitFor(notifier, o_.common.ready_timeout_s, [&] {
        return state_out->matchedReaders() >= o_.wait_subscribers && actuator_in->matchedWriters() >= 1 &&
               disturbance_in->matchedWriters() >= 1 && (!sync_out || sync_out->matchedReaders() >= 1);
      })) {
    spdlog::error("{}: peers not matched within {} s (state readers {}/{}, allocator {}, disturbance {})", name,
                  o_.common.ready_timeout_s, state_out->matchedReaders(), o_.wait_subscribers,
                  actuator_in->matchedWriters(), disturbance_in->matchedWriters());
    return stopRequested() ? 0 : 1;
  }
  awaitTopsideReaders(notifier, o_.common, *telemetry_out);
  announceReady(name);
  while (o_.start_signal && !startRequested() && !stopRequested()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }

  State x;
  x << sc.initial_eta, sc.initial_nu;
  ThrustVec u = ThrustVec::Zero(act.count());
  ThrustVec esc = ThrustVec::Constant(act.count(), act.esc.empty() ? 0.0 : act.esc.front().esc_neutral_us);
  Vec6 tau_e = Vec6::Zero();
  long long late = 0, held_disturbance = 0;
  std::vector<double> latency_ms;
  latency_ms.reserve(static_cast<size_t>(total));
  const auto publish = [&](long long k) {
    // The step's stamp: when its first sample goes out (the latency and the
    // stages of every service count from it).
    const long long stamp = steadyNanos();
    // The sensors and their sync marker first: they start the control chain
    // (navigator, controller, allocator, back here). The health and the state
    // go after them, so that their readers (disturbance, logger, recorder)
    // no longer take the cores while the chain's trigger is still being
    // written (issue #14).
    if (sensors) {
      // What reached the vehicle computer by this sample, then the count.
      SensorMessages sm = toMessages(sensors->deliver(static_cast<double>(k) * dt), k, static_cast<double>(k) * dt);
      for (const auto& x : sm.imu) imu_out->write(x);
      for (const auto& x : sm.attitude) attitude_out->write(x);
      for (const auto& x : sm.depth) depth_out->write(x);
      for (const auto& x : sm.dvl) dvl_out->write(x);
      for (const auto& x : sm.fix) fix_out->write(x);
      sm.sync.state_stamp_ns(stamp);
      sync_out->write(sm.sync);
      stages.mark(kTrigger, stamp);
    }
    // The health before the state: the controller reads it with the estimate
    // of the same step, which under sensors "ideal" is the state passed through.
    const sim::HealthSample hs = sim::simulatedHealth(injections, static_cast<double>(k) * dt);
    msg::VehicleHealth h;
    h.step(k);
    h.sim_time_s(static_cast<double>(k) * dt);
    h.leak(hs.leak);
    h.battery_v(hs.battery_v);
    h.stamp_ns(stamp);
    health_out->write(h);
    msg::VehicleState m;
    m.step(k);
    m.sim_time_s(static_cast<double>(k) * dt);
    for (int i = 0; i < 6; ++i) {
      m.eta()[static_cast<size_t>(i)] = x(i);
      m.nu()[static_cast<size_t>(i)] = x(6 + i);
    }
    m.measured(false);
    m.stamp_ns(stamp);
    state_out->write(m);
    if (!sensors) stages.mark(kTrigger, stamp);
    if (ops::isTelemetryStep(k, dt, telemetry_hz)) telemetry_out->write(m);
    stages.mark(kWritten, stamp);
    stages.markAt(kPeriod, stamp, previous_stamp);
    previous_stamp = stamp;
    return stamp;
  };

  const auto t0 = Clock::now();
  auto tick = t0;
  int rc = 0;
  long long k = 0, stamp = 0;
  bool have_u = false, have_d = false;
  // This step's command and disturbance, from what has arrived.
  const auto drain = [&] {
    msg::ActuatorCommand a;
    Clock::time_point arrived;
    while (actuator_in->take(&a, &arrived)) {
      if (a.step() > k) continue;  // cannot be for a state not yet published
      if (a.step() == k) {
        have_u = true;
        if (a.state_stamp_ns() == stamp) {
          stages.markAt(kActuatorIn, arrived, stamp);
          latency_ms.push_back(
              std::chrono::duration<double, std::milli>(arrived.time_since_epoch() - std::chrono::nanoseconds(stamp)).count());
        }
      }
      u = thrustOf(a.thrust(), act.count());  // the newest command is held
      esc = thrustOf(a.esc_us(), act.count());
    }
    msg::Disturbance d;
    Clock::time_point d_arrived;
    while (disturbance_in->take(&d, &d_arrived)) {
      if (d.step() > k) continue;
      if (d.step() == k) {
        have_d = true;
        stages.markAt(kDisturbanceIn, d_arrived, stamp);
      }
      tau_e = vec6(d.tau_e());
    }
  };
  // Step k: the plant from x under u and tau_e; false if it failed (rc 1).
  const auto integrate = [&] {
    stages.mark(kWoken, stamp);
    State next;
    if (sensors) sim::applySensorInjections(injections, static_cast<double>(k) * dt, sensors.get());
    const long long n0 = k * plant.substeps();
    const model::SubstepObserver observe = [&](int i, const State& xs, const State& xd) { sensors->observe(n0 + i, xs, xd); };
    const model::SubstepObserver none;
    const model::PlantStatus ps = act.esc.empty() ? plant.step(x, u, tau_e, &next, sensors ? observe : none)
                                                  : plant.stepEsc(x, &bank, esc, tau_e, &next, sensors ? observe : none);
    if (ps != model::PlantStatus::kOk) {
      spdlog::error("{}: step {}: {}", name, k, model::toString(ps));
      rc = 1;
      return false;
    }
    x = next;
    stages.mark(kStepped, stamp);
    return true;
  };
  if (!o_.common.realtime) {
    // Lockstep: each step is integrated, and the next one published, on the
    // receive thread that brought the last of its command and disturbance
    // (Notifier::setInline), as the bare bus does: no wake of this loop per
    // step (issue #14). However long they take; never on a clock.
    std::atomic<bool> done{false};
    const auto body = [&] {
      if (done || stopRequested()) return;
      drain();
      while (have_u && have_d) {
        if (!integrate() || ++k == total) {
          done = true;
          notifier.notify();
          return;
        }
        have_u = have_d = false;
        stamp = publish(k);
        drain();
      }
    };
    if (total > 0) stamp = publish(0);
    notifier.setInline(body);
    while (total > 0 && !done && !stopRequested()) {
      notifier.waitUntil(Clock::now() + std::chrono::milliseconds(100));
      notifier.runInlineFromLoop();
    }
    notifier.setInline({});  // before the body's state goes
  } else {
    for (; k < total && !stopRequested(); ++k) {
      stamp = publish(k);
      have_u = have_d = false;
      // Real time: until the next tick; a missing command is held and counted.
      tick += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(dt));
      while (Clock::now() < tick && !stopRequested()) {
        drain();
        notifier.waitUntil(tick);
      }
      drain();
      if (!have_u) ++late;
      if (!have_d) ++held_disturbance;
      if (stopRequested() || !integrate()) break;
    }
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  if (rc == 0 && k == total) publish(total);  // the final state
  // Give the last samples time to leave before the participant goes.
  std::this_thread::sleep_for(std::chrono::milliseconds(50));

  JsonWriter j;
  j.beginObject();
  j.field("steps", k).field("complete", k == total).field("wall_s", wall);
  j.field("realtime_factor", wall > 0 ? static_cast<double>(k) * dt / wall : 0.0);
  j.field("late_commands", late).field("held_disturbances", held_disturbance);
  j.key("latency_ms_p50");
  latency_ms.empty() ? j.null() : j.value(sim::percentile(latency_ms, 50));
  j.key("latency_ms_p99");
  latency_ms.empty() ? j.null() : j.value(sim::percentile(latency_ms, 99));
  j.field("latency_samples", static_cast<long long>(latency_ms.size()));
  j.key("actuator_in").raw(countersJson(actuator_in->counters()));
  j.key("disturbance_in").raw(countersJson(disturbance_in->counters()));
  j.key("stages").raw(stages.json());
  j.endObject();
  announceStats(name, j.str(), *participant);
  return rc;
}

}  // namespace holdfast::service
