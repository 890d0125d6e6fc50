#include "services/disturbance/disturbance_node.h"

#include <spdlog/spdlog.h>

#include "common/config/setup.h"
#include "common/model/disturbance.h"
#include "common/util/json.h"
#include "services/common/messages.h"

namespace holdfast::service {

int runDisturbance(const CommonOptions& o) {
  const std::string name = "holdfast-disturbance";
  const config::LoadedConfig lc = loadConfigOrExit(name, o.config_file);
  const config::ScenarioSpec sc = config::scenario(lc.merged, "");
  const double dt = lc.merged.control().sample_period_s();
  model::DisturbanceGenerator gen(sc.disturbance, dt);

  auto participant = makeParticipant(name, o);
  transport::Notifier notifier;
  const std::string qos = controlProfile(o);
  auto state_in = participant->reader<msg::VehicleState>(transport::topic::kVehicleState, qos, &notifier,
                                                         transport::Ordering::kStrictStep);
  auto out = participant->writer<msg::Disturbance>(transport::topic::kDisturbance, qos);
  if (!waitFor(notifier, o.ready_timeout_s, [&] { return state_in->matchedWriters() >= 1 && out->matchedReaders() >= 1; })) {
    spdlog::error("{}: peers not matched within {} s", name, o.ready_timeout_s);
    return stopRequested() ? 0 : 1;
  }
  announceReady(name);
  long long published = 0;
  Vec6 tau = Vec6::Zero();
  while (!stopRequested()) {
    notifier.waitUntil(Clock::now() + std::chrono::milliseconds(100));
    msg::VehicleState s;
    while (state_in->take(&s)) {
      // The generator is advanced sample by sample, so a given seed gives the
      // same sequence whatever was skipped.
      while (gen.step() <= s.step()) tau = gen.next();
      msg::Disturbance d;
      d.step(s.step());
      d.sim_time_s(s.sim_time_s());
      put(d.tau_e(), tau);
      out->write(d);
      ++published;
    }
  }
  JsonWriter j;
  j.beginObject().field("published", published).key("state_in").raw(countersJson(state_in->counters())).endObject();
  announceStats(name, j.str(), *participant);
  return 0;
}

}  // namespace holdfast::service
