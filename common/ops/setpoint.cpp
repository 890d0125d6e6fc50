#include "common/ops/setpoint.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "common/model/dynamics.h"

namespace holdfast::ops {

namespace {

const char* const kNames[6] = {"x", "y", "z", "phi", "theta", "psi"};

std::string show(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

bool checkSetpoint(model::Vec6* eta_io, const OperationsSpec& ops, std::string* why) {
  model::Vec6& eta = *eta_io;
  for (int k = 0; k < 6; ++k) {
    if (!std::isfinite(eta(k))) {
      *why = std::string("setpoint ") + kNames[k] + " = " + show(eta(k)) + ": not finite";
      return false;
    }
  }
  for (int k = 0; k < 3; ++k) {
    if (eta(k) < ops.setpoint_min_m(k) || eta(k) > ops.setpoint_max_m(k)) {
      *why = std::string("setpoint ") + kNames[k] + " = " + show(eta(k)) + " m is outside the operating box [" +
             show(ops.setpoint_min_m(k)) + ", " + show(ops.setpoint_max_m(k)) +
             "] m (operations.setpoint_min_m / setpoint_max_m)";
      return false;
    }
  }
  for (int k = 3; k < 6; ++k) eta(k) = model::wrapAngle(eta(k));
  for (int k = 3; k < 5; ++k) {
    if (std::abs(eta(k)) > ops.setpoint_max_tilt_rad) {
      *why = std::string("setpoint ") + kNames[k] + " = " + show(eta(k)) + " rad exceeds the tilt limit " +
             show(ops.setpoint_max_tilt_rad) + " rad (operations.setpoint_max_tilt_rad)";
      return false;
    }
  }
  return true;
}

std::optional<model::Vec6> parseSetpoint(const std::string& text, const OperationsSpec& ops, std::string* why) {
  model::Vec6 eta;
  std::stringstream ss(text);
  std::string item;
  int i = 0;
  while (std::getline(ss, item, ',')) {
    if (i >= 6) {
      *why = "setpoint '" + text + "': more than six values (x,y,z,phi,theta,psi)";
      return std::nullopt;
    }
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || end == item.c_str() || *end != '\0') {
      *why = std::string("setpoint ") + kNames[i] + " = '" + item + "': not a number";
      return std::nullopt;
    }
    eta(i++) = v;  // non-finite values are refused by checkSetpoint
  }
  if (i != 6) {
    *why = "setpoint '" + text + "': " + std::to_string(i) + " values, expected six (x,y,z,phi,theta,psi in m and rad)";
    return std::nullopt;
  }
  if (!checkSetpoint(&eta, ops, why)) return std::nullopt;
  return eta;
}

bool isTelemetryStep(long long step, double sample_period_s, double telemetry_rate_hz) {
  const long long every = std::max(1LL, std::llround(1.0 / (telemetry_rate_hz * sample_period_s)));
  return step % every == 0;
}

bool holdingLastSetpoint(bool received_any, double age_s, bool publisher_alive, double lifetime_s) {
  return received_any && (age_s > lifetime_s || !publisher_alive);
}

}  // namespace holdfast::ops
