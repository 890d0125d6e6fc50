// The topside's picture of the vehicle, from what crosses the link: the last
// controller status, allocator status and state telemetry, the events, and
// the link's health (age of the newest sample, outages). `holdfast monitor`
// prints it; the station (issue #13) serves it to the web console.
#pragma once

#include <deque>
#include <optional>
#include <string>

#include "services/common/messages.h"
#include "services/common/service.h"

namespace holdfast::service {

struct VehicleView {
  std::optional<msg::ControllerStatus> status;
  std::optional<msg::AllocatorStatus> alloc;
  std::optional<msg::VehicleState> state;
  std::deque<msg::Event> events;  // the newest kMaxEvents
  std::optional<Clock::time_point> last_rx;  // anything from the vehicle
  Clock::time_point state_arrived{};         // when the newest state arrived
  long long status_rx = 0, alloc_rx = 0, state_rx = 0, events_rx = 0;
  long long outages = 0;
  double longest_gap_s = 0.0;
  double link_timeout_s = 1.5;

  static constexpr size_t kMaxEvents = 50;

  // Counts a sample that arrived at `at` (a gap over the link timeout is an outage).
  void received(Clock::time_point at);
  void add(const msg::ControllerStatus& s, Clock::time_point at);
  void add(const msg::AllocatorStatus& a, Clock::time_point at);
  void add(const msg::VehicleState& v, Clock::time_point at);
  void add(const msg::Event& e, Clock::time_point at);
  double linkAge(Clock::time_point now) const;
  // "no data", "lost" or "ok".
  const char* link(Clock::time_point now) const;
};

const char* lawName(int code);
const char* statusName(int code);

// One JSON object: link, pose, error, mode, solver, setpoint, thrusters.
// `full` (the console) adds the per-thruster arrays, the reference preview,
// the events and the wall clock of the snapshot.
std::string snapshotJson(const VehicleView& m, Clock::time_point now, bool full = false);

}  // namespace holdfast::service
