// The operator's side of the split deployment, as pure functions: checking a
// setpoint before it is sent, and the vehicle's rule for holding the last
// one. No DDS, files or clocks (times are arguments).
#pragma once

#include <optional>
#include <string>

#include "common/model/types.h"

namespace holdfast::ops {

struct OperationsSpec {
  double telemetry_rate_hz = 10.0;
  double link_status_rate_hz = 2.0;  // issue #13: the link's status topics
  double setpoint_lifetime_s = 5.0;
  model::Vec3 setpoint_min_m = model::Vec3::Constant(-50.0);
  model::Vec3 setpoint_max_m = model::Vec3::Constant(50.0);
  double setpoint_max_tilt_rad = 0.5;
  double setpoint_ack_timeout_s = 5.0;
  double link_timeout_s = 1.5;
};

// Parses "x,y,z,phi,theta,psi" (m, rad), checks it is finite and inside the
// box and tilt limit, and wraps the angles to (-pi, pi]. On failure returns
// nullopt and sets *why to a message naming the field and value.
std::optional<model::Vec6> parseSetpoint(const std::string& text, const OperationsSpec& ops, std::string* why);

// The same checks on a setpoint that arrived (the vehicle applies them too:
// a setpoint outside the box is refused whoever sent it). Wraps the angles.
bool checkSetpoint(model::Vec6* eta, const OperationsSpec& ops, std::string* why);

// Every sample_period-th state to send as telemetry: a state step k is sent
// when it is the first of its telemetry period (k = 0 always).
bool isTelemetryStep(long long step, double sample_period_s, double telemetry_rate_hz);

// Holding the last setpoint: the one in use is older than its lifetime, or
// its publisher is gone (no matched writer). A configured setpoint (none
// received yet) is never "held".
bool holdingLastSetpoint(bool received_any, double age_s, bool publisher_alive, double lifetime_s);

}  // namespace holdfast::ops
