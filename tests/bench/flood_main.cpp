// holdfast_bench_flood: publishes the four busiest Holdfast topics at a fixed
// total rate for the logger benchmark (`tools/holdfast bench logger`), as
// real participants in their own process. Each topic's steps count up from 1,
// so the logger's validation accepts every sample and a count of the log's
// events per channel against the published counts gives the drops.
//
// usage: holdfast_bench_flood DOMAIN PROFILE_XML RATE_PER_S SECONDS
// Prints one JSON line: {"published": {topic: count}, "wall_s": s}.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

#include "common/transport/transport.h"
#include "idl/ControllerStatus.h"
#include "idl/Disturbance.h"
#include "idl/ThrustCommand.h"
#include "idl/VehicleState.h"

namespace t = holdfast::transport::topic;
namespace msg = holdfast::msg;

int main(int argc, char** argv) {
  if (argc != 5) {
    std::fprintf(stderr, "usage: holdfast_bench_flood DOMAIN PROFILE_XML RATE_PER_S SECONDS\n");
    return 2;
  }
  const int domain = std::atoi(argv[1]);
  const double rate = std::atof(argv[3]);
  const double seconds = std::atof(argv[4]);
  if (!(rate > 0 && rate <= 1e6) || !(seconds > 0 && seconds <= 3600)) {
    std::fprintf(stderr, "holdfast_bench_flood: RATE_PER_S in (0, 1e6], SECONDS in (0, 3600]\n");
    return 2;
  }
  holdfast::transport::ParticipantOptions po;
  po.domain = domain;
  po.name = "holdfast-bench-flood";
  po.profiles_file = argv[2];
  holdfast::transport::Participant p(po);
  auto state = p.writer<msg::VehicleState>(t::kVehicleState, "realtime");
  auto dist = p.writer<msg::Disturbance>(t::kDisturbance, "realtime");
  auto cmd = p.writer<msg::ThrustCommand>(t::kThrustCommand, "realtime");
  auto status = p.writer<msg::ControllerStatus>(t::kControllerStatus, "lockstep");
  for (int i = 0; i < 500 && (state->matchedReaders() < 1 || dist->matchedReaders() < 1 || cmd->matchedReaders() < 1 ||
                              status->matchedReaders() < 1); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (state->matchedReaders() < 1 || status->matchedReaders() < 1) {
    std::fprintf(stderr, "holdfast_bench_flood: no logger on domain %d after 10 s\n", domain);
    return 1;
  }
  // Matching is not symmetric: a writer can see the reader a few ms before
  // the reader knows the writer, and best-effort samples sent in between are
  // lost by design (the logger counts them as lost). The benchmark measures
  // sustained throughput, so it lets discovery finish first.
  std::this_thread::sleep_for(std::chrono::seconds(1));
  msg::VehicleState vs;
  msg::Disturbance d;
  msg::ThrustCommand tc;
  tc.thrust().fill(1.0);
  tc.thruster_count(6);
  msg::ControllerStatus cs;
  cs.warm_start().assign(30, 2.0);  // the size of a nominal LBMPC status
  cs.detail("flood");
  long long n[4] = {0, 0, 0, 0};
  const auto t0 = std::chrono::steady_clock::now();
  const auto tick = std::chrono::microseconds(1000);
  const long long total = static_cast<long long>(rate * seconds);
  long long sent = 0;
  for (long long ms = 1; sent < total; ++ms) {
    std::this_thread::sleep_until(t0 + ms * tick);
    const long long due = std::min(total, static_cast<long long>(rate * static_cast<double>(ms) * 1e-3));
    for (; sent < due; ++sent) {
      switch (sent % 4) {
        case 0: vs.step(++n[0]); vs.sim_time_s(static_cast<double>(n[0]) * 0.02); state->write(vs); break;
        case 1: d.step(++n[1]); dist->write(d); break;
        case 2: tc.step(++n[2]); cmd->write(tc); break;
        default: cs.step(++n[3]); status->write(cs); break;
      }
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("{\"published\": {\"%s\": %lld, \"%s\": %lld, \"%s\": %lld, \"%s\": %lld}, \"wall_s\": %.3f}\n",
              t::kVehicleState, n[0], t::kDisturbance, n[1], t::kThrustCommand, n[2], t::kControllerStatus, n[3], wall);
  // Give reliable readers time to take the last samples before the writers go.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  return 0;
}
