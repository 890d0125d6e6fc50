// Fault injection for sim and sil (issue #11): --inject KIND@T[+DURATION],
// KIND one of dvl, fix, depth, imu (the sensor goes silent), fix_outliers
// (every fix is off by the configured outlier distance) or thruster:I
// (thruster I gives no thrust). Without +DURATION the fault is permanent.
// --fail-thruster I@T is thruster:I@T.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "common/nav/sensors.h"

namespace holdfast::sim {

struct Injection {
  std::string text;            // as given, for messages and the summary
  bool thruster = false;
  int thruster_index = -1;     // thruster:I
  nav::SensorKind sensor = nav::SensorKind::kDvl;
  bool fix_outliers = false;   // fix_outliers: the fix keeps coming, wrong
  double start_s = 0.0;
  double duration_s = std::numeric_limits<double>::infinity();  // permanent
  double end_s() const { return start_s + duration_s; }
  bool permanent() const { return duration_s == std::numeric_limits<double>::infinity(); }
  bool activeAt(double t) const { return t >= start_s - 1e-9 && t < end_s() - 1e-9; }
};

// Throws config::ConfigError naming the flag and the text.
Injection parseInjection(const std::string& text, int thrusters);
// "I@T" of --fail-thruster: a permanent thruster:I@T.
Injection parseThrusterFailureFlag(const std::string& text, int thrusters);

}  // namespace holdfast::sim
