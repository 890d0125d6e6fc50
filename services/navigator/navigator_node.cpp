#include "services/navigator/navigator_node.h"

#include <spdlog/spdlog.h>

#include <deque>
#include <map>

#include "common/config/setup.h"
#include "common/util/json.h"
#include "services/common/nav_messages.h"
#include "services/common/stage_times.h"

namespace holdfast::service {

namespace {

struct Counts {
  size_t imu = 0, attitude = 0, depth = 0, dvl = 0, fix = 0;
};

}  // namespace

int runNavigator(const NavigatorNodeOptions& o) {
  const std::string name = "holdfast-navigator";
  const config::LoadedConfig lc = loadConfigOrExit(name, o.common.config_file);
  const config::Config& c = lc.merged;
  const bool realistic = config::realisticSensors(c);
  nav::FilterOptions fo;
  try {
    if (realistic) fo = config::filterOptions(c);
  } catch (const config::ConfigError& e) {
    spdlog::error("{}: {}", name, e.what());
    return 2;
  }
  nav::Navigator navigator(fo);
  const double dt = c.control().sample_period_s();

  auto participant = makeParticipant(name, o.common);
  transport::Notifier notifier;
  const std::string qos = controlProfile(o.common);
  namespace t = transport::topic;
  using transport::Ordering;
  auto nav_out = participant->writer<msg::NavigationState>(t::kNavigationState, qos);
  std::unique_ptr<transport::Reader<msg::VehicleState>> state_in;
  std::unique_ptr<transport::Reader<msg::Imu>> imu_in;
  std::unique_ptr<transport::Reader<msg::Attitude>> attitude_in;
  std::unique_ptr<transport::Reader<msg::Depth>> depth_in;
  std::unique_ptr<transport::Reader<msg::Dvl>> dvl_in;
  std::unique_ptr<transport::Reader<msg::PositionFix>> fix_in;
  std::unique_ptr<transport::Reader<msg::SensorSync>> sync_in;
  if (realistic) {
    // Several samples a step: ordered by measurement time in the filter, not here.
    imu_in = participant->reader<msg::Imu>(t::kImu, "sensors", &notifier, Ordering::kAny, 1 << 14);
    attitude_in = participant->reader<msg::Attitude>(t::kAttitude, "sensors", &notifier, Ordering::kAny);
    depth_in = participant->reader<msg::Depth>(t::kDepth, "sensors", &notifier, Ordering::kAny);
    dvl_in = participant->reader<msg::Dvl>(t::kDvl, "sensors", &notifier, Ordering::kAny);
    fix_in = participant->reader<msg::PositionFix>(t::kPositionFix, "sensors", &notifier, Ordering::kAny);
    sync_in = participant->reader<msg::SensorSync>(t::kSensorSync, qos, &notifier, Ordering::kStrictStep);
  } else {
    state_in = participant->reader<msg::VehicleState>(t::kVehicleState, qos, &notifier, Ordering::kStrictStep);
  }
  if (!waitFor(notifier, o.common.ready_timeout_s, [&] {
        return nav_out->matchedReaders() >= 1 &&
               (realistic ? sync_in->matchedWriters() >= 1 && imu_in->matchedWriters() >= 1 : state_in->matchedWriters() >= 1);
      })) {
    spdlog::error("{}: peers not matched within {} s", name, o.common.ready_timeout_s);
    return stopRequested() ? 0 : 1;
  }
  announceReady(name);

  // Samples by the step they were delivered in, until their step is processed.
  // Issue #14: the step's stages, from its state's stamp (stage_times.h).
  enum { kIn, kWoken, kWritten };
  StageTimes stages({realistic ? "sync_in" : "state_in", "woken", "written"});
  std::map<long long, SensorMessages> pending;
  std::deque<msg::SensorSync> syncs;
  long long published = 0, incomplete = 0, late_samples = 0, last_step = -1;
  const auto drain = [&] {
    msg::Imu a;
    while (imu_in->take(&a)) pending[a.step()].imu.push_back(a);
    msg::Attitude b;
    while (attitude_in->take(&b)) pending[b.step()].attitude.push_back(b);
    msg::Depth d;
    while (depth_in->take(&d)) pending[d.step()].depth.push_back(d);
    msg::Dvl v;
    while (dvl_in->take(&v)) pending[v.step()].dvl.push_back(v);
    msg::PositionFix f;
    while (fix_in->take(&f)) pending[f.step()].fix.push_back(f);
    msg::SensorSync s;
    Clock::time_point arrived;
    while (sync_in->take(&s, &arrived)) {
      stages.markAt(kIn, arrived, s.state_stamp_ns());
      syncs.push_back(s);
    }
  };
  const auto complete = [&](const msg::SensorSync& s) {
    const auto it = pending.find(s.step());
    const SensorMessages empty;
    const SensorMessages& m = it == pending.end() ? empty : it->second;
    return m.imu.size() >= s.imu() && m.attitude.size() >= s.attitude() && m.depth.size() >= s.depth() &&
           m.dvl.size() >= s.dvl() && m.fix.size() >= s.fix();
  };
  const auto process = [&](const msg::SensorSync& s) {
    // This step's samples, and (real time) any that came after their step.
    nav::SensorFrame frame;
    for (auto it = pending.begin(); it != pending.end() && it->first <= s.step();) {
      if (it->first < s.step()) late_samples += static_cast<long long>(it->second.imu.size() + it->second.attitude.size() +
                                                                      it->second.depth.size() + it->second.dvl.size() +
                                                                      it->second.fix.size());
      for (const auto& m : it->second.imu) addToFrame(m, &frame);
      for (const auto& m : it->second.attitude) addToFrame(m, &frame);
      for (const auto& m : it->second.depth) addToFrame(m, &frame);
      for (const auto& m : it->second.dvl) addToFrame(m, &frame);
      for (const auto& m : it->second.fix) addToFrame(m, &frame);
      it = pending.erase(it);
    }
    stages.mark(kWoken, s.state_stamp_ns());
    const nav::NavEstimate est = navigator.step(static_cast<double>(s.step()) * dt, frame);
    msg::NavigationState m = toMessage(est, s.step());
    m.state_stamp_ns(s.state_stamp_ns());
    nav_out->write(m);
    stages.mark(kWritten, s.state_stamp_ns());
    ++published;
    last_step = s.step();
  };

  // Run where a sample is delivered (Notifier::setInline): the step is
  // filtered and published on the receive thread that brought its sync
  // marker, without waking this loop (issue #14). Nothing in it waits.
  const auto body = [&] {
    if (!realistic) {
      msg::VehicleState s;
      Clock::time_point arrived;
      while (state_in->take(&s, &arrived)) {
        stages.markAt(kIn, arrived, s.stamp_ns());
        stages.mark(kWoken, s.stamp_ns());
        nav_out->write(truthMessage(s));
        stages.mark(kWritten, s.stamp_ns());
        ++published;
        last_step = s.step();
      }
      return;
    }
    drain();
    while (!syncs.empty()) {
      const msg::SensorSync& s = syncs.front();
      if (!o.common.realtime && !complete(s)) {
        // Lockstep: wait for the rest while the plant is alive; never on a clock.
        if (sync_in->hasLiveWriter()) break;
        ++incomplete;
      }
      process(s);
      syncs.pop_front();
    }
  };
  notifier.setInline(body);
  while (!stopRequested()) {
    notifier.waitUntil(Clock::now() + std::chrono::milliseconds(20));
    notifier.runInlineFromLoop();
  }
  notifier.setInline({});  // before the body's state goes
  JsonWriter j;
  j.beginObject();
  j.field("sensors", std::string(realistic ? "realistic" : "ideal")).field("published", published);
  j.field("last_step", last_step).field("incomplete_steps", incomplete).field("late_samples", late_samples);
  if (realistic) {
    j.key("imu_in").raw(countersJson(imu_in->counters()));
    j.key("attitude_in").raw(countersJson(attitude_in->counters()));
    j.key("depth_in").raw(countersJson(depth_in->counters()));
    j.key("dvl_in").raw(countersJson(dvl_in->counters()));
    j.key("fix_in").raw(countersJson(fix_in->counters()));
    j.key("sync_in").raw(countersJson(sync_in->counters()));
  } else {
    j.key("state_in").raw(countersJson(state_in->counters()));
  }
  j.key("stages").raw(stages.json());
  j.endObject();
  announceStats(name, j.str(), *participant);
  return 0;
}

}  // namespace holdfast::service
