// holdfast replay LOG --publish [--rate X] [--domain N]: the recorded inputs
// of the controller re-published on DDS, at the recorded pace. Linked into
// holdfast-cli-dds only (services/cli/replay.h).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <thread>

#include "common/transport/transport.h"
#include "services/cli/log_data.h"
#include "services/cli/replay.h"
#include "services/cli/run_common.h"
#include "services/common/messages.h"

namespace holdfast::cli {

int publishLog(const ReplayFlags& f, const LogData& d) {
  if (!(f.rate > 0.0) || !std::isfinite(f.rate)) {
    std::fprintf(stderr, "holdfast replay: --rate %g: must be a positive number\n", f.rate);
    return 2;
  }
  const int domain = f.domain >= 0 ? f.domain : 0;
  transport::ParticipantOptions po;
  po.domain = domain;
  po.name = f.identity;
  po.profiles_file = f.dds_profile.empty() ? sourcePath("deploy/dds/sil.xml") : f.dds_profile;
  po.security_dir = f.secure_dir;
  std::unique_ptr<transport::Participant> p;
  try {
    p = std::make_unique<transport::Participant>(po);
  } catch (const transport::TransportError& e) {
    std::fprintf(stderr, "holdfast replay: %s\n", e.what());
    return 2;
  }
  namespace t = transport::topic;
  // The controller's inputs, as the vehicle would give them: the recorded
  // navigation state (logs from before issue #11: the plant's state as it).
  auto state = p->writer<msg::NavigationState>(t::kNavigationState, "realtime");
  auto dist = p->writer<msg::Disturbance>(t::kDisturbance, "realtime");
  auto act = p->writer<msg::ActuatorCommand>(t::kActuatorCommand, "realtime");
  auto health = p->writer<msg::AllocatorStatus>(t::kAllocatorStatus, "lockstep");
  // Only the operator identity may publish setpoints (deploy/security/make-pki):
  // under DDS Security the replay's own identity re-publishes the rest.
  std::unique_ptr<transport::Writer<msg::Setpoint>> sp;
  try {
    sp = p->writer<msg::Setpoint>(t::kSetpoint, "setpoint");
  } catch (const transport::TransportError& e) {
    if (f.secure_dir.empty()) throw;
    std::fprintf(stderr, "holdfast replay: not re-publishing the %zu recorded setpoints: identity %s may not publish "
                 "%s (%s)\n", d.setpoints.size(), f.identity.c_str(), t::kSetpoint, e.what());
  }
  std::fprintf(stderr, "holdfast replay: publishing %zu steps of %s on DDS domain %d at %.2fx\n",
               d.steps->states().size(), f.log.c_str(), domain, f.rate);
  if (sp) {
    for (const auto& [ts, s] : d.setpoints) sp->write(s);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const double sim0 = d.steps->states().empty() ? 0.0 : d.steps->states().begin()->second.sim_time_s();
  long long published = 0;
  for (const auto& [k, s] : d.steps->states()) {
    const auto due = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>((s.sim_time_s() - sim0) / f.rate));
    std::this_thread::sleep_until(due);
    if (const auto a = d.steps->actuators().find(k - 1); a != d.steps->actuators().end()) act->write(a->second);
    if (const auto h = d.steps->healths().find(k - 1); h != d.steps->healths().end()) health->write(h->second);
    if (const auto di = d.steps->disturbances().find(k); di != d.steps->disturbances().end()) dist->write(di->second);
    const auto nv = d.steps->navigation().find(k);
    msg::NavigationState out = nv != d.steps->navigation().end() ? nv->second : service::truthMessage(s);
    out.state_stamp_ns(service::steadyNanos());
    state->write(out);
    ++published;
  }
  std::printf("published %lld states (and their disturbances, applied thrusts, health) on domain %d\n", published, domain);
  return 0;
}
}  // namespace holdfast::cli
