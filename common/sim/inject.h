// Fault injection for sim and sil (issue #11): --inject KIND@T[+DURATION],
// KIND one of dvl, fix, depth, imu (the sensor goes silent), fix_outliers
// (every fix is off by the configured outlier distance) or thruster:I
// (thruster I gives no thrust); and for the vehicle's failsafes (issue #12)
// link (the operator heartbeat stops), nav (the DVL and the fix both stop),
// leak and battery (vehicle_health reports a leak, a low battery) and estop
// (an E-stop arrives; no duration). Without +DURATION the fault is permanent.
// --fail-thruster I@T is thruster:I@T.
#pragma once

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "common/nav/sensors.h"

namespace holdfast::sim {

enum class OpsFault { kNone, kLink, kNav, kLeak, kBattery, kEstop };

struct Injection {
  std::string text;            // as given, for messages and the summary
  OpsFault ops = OpsFault::kNone;  // one of the vehicle's failsafe faults
  bool thruster = false;
  int thruster_index = -1;     // thruster:I
  nav::SensorKind sensor = nav::SensorKind::kDvl;
  bool fix_outliers = false;   // fix_outliers: the fix keeps coming, wrong
  double start_s = 0.0;
  double duration_s = std::numeric_limits<double>::infinity();  // permanent
  double end_s() const { return start_s + duration_s; }
  bool permanent() const { return duration_s == std::numeric_limits<double>::infinity(); }
  bool activeAt(double t) const { return t >= start_s - 1e-9 && t < end_s() - 1e-9; }
  // A sensor outage or outlier fault (what the sensor simulator applies).
  bool sensorFault() const { return !thruster && (ops == OpsFault::kNone || ops == OpsFault::kNav); }
};

// Whether a fault of this kind is active at t.
bool opsFaultActive(const std::vector<Injection>& injections, OpsFault kind, double t);
// The simulated vehicle_health of SIL: 16 V and dry, a leak while
// --inject leak is active, 13 V while --inject battery is.
struct HealthSample {
  bool leak = false;
  double battery_v = 16.0;
};
HealthSample simulatedHealth(const std::vector<Injection>& injections, double t);

// The "inject" events due at step k: each injection's start and end.
std::vector<std::pair<double, std::string>> injectionEvents(const std::vector<Injection>& injections, long long k, double dt);

// An E-stop injection arrives at step k (the first step at or after its time).
bool estopDue(const std::vector<Injection>& injections, long long k, double dt);

// Throws config::ConfigError naming the flag and the text.
Injection parseInjection(const std::string& text, int thrusters);
// "I@T" of --fail-thruster: a permanent thruster:I@T.
Injection parseThrusterFailureFlag(const std::string& text, int thrusters);

}  // namespace holdfast::sim
