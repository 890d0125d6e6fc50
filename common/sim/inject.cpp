#include "common/sim/inject.h"

#include <cmath>
#include <cstdlib>

#include "common/config/loader.h"

namespace holdfast::sim {

namespace {

bool number(const std::string& s, double* out) {
  if (s.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

}  // namespace

Injection parseInjection(const std::string& text, int thrusters) {
  const auto bad = [&](const std::string& why) {
    return config::ConfigError("command line --inject = '" + text + "': " + why +
                               " (expected KIND@T[+DURATION], KIND one of dvl, fix, depth, imu, fix_outliers, thruster:I, link, nav, leak, battery, estop)");
  };
  Injection in;
  in.text = text;
  const size_t at = text.find('@');
  if (at == std::string::npos) throw bad("no '@'");
  const std::string kind = text.substr(0, at), when = text.substr(at + 1);
  if (kind.rfind("thruster:", 0) == 0) {
    double i = 0;
    if (!number(kind.substr(9), &i) || i != std::floor(i) || i < 0 || i >= thrusters) {
      throw bad("thruster index '" + kind.substr(9) + "' is not one of 0.." + std::to_string(thrusters - 1));
    }
    in.thruster = true;
    in.thruster_index = static_cast<int>(i);
  } else if (kind == "imu" || kind == "dvl" || kind == "fix" || kind == "depth") {
    nav::parseSensorKind(kind, &in.sensor);
  } else if (kind == "fix_outliers") {
    in.sensor = nav::SensorKind::kFix;
    in.fix_outliers = true;
  } else if (kind == "link") {
    in.ops = OpsFault::kLink;
  } else if (kind == "nav") {
    in.ops = OpsFault::kNav;
  } else if (kind == "leak") {
    in.ops = OpsFault::kLeak;
  } else if (kind == "battery") {
    in.ops = OpsFault::kBattery;
  } else if (kind == "estop") {
    in.ops = OpsFault::kEstop;
  } else {
    throw bad("unknown kind '" + kind + "'");
  }
  const size_t plus = when.find('+');
  if (!number(when.substr(0, plus), &in.start_s) || in.start_s < 0) throw bad("start time '" + when.substr(0, plus) + "'");
  if (plus != std::string::npos) {
    if (!number(when.substr(plus + 1), &in.duration_s) || !(in.duration_s > 0)) {
      throw bad("duration '" + when.substr(plus + 1) + "' must be a positive number of seconds");
    }
  }
  if (in.ops == OpsFault::kEstop && plus != std::string::npos) {
    throw bad("an E-stop takes no duration: it is latched until a reset");
  }
  return in;
}

bool opsFaultActive(const std::vector<Injection>& injections, OpsFault kind, double t) {
  for (const Injection& in : injections) {
    if (in.ops == kind && in.activeAt(t)) return true;
  }
  return false;
}

HealthSample simulatedHealth(const std::vector<Injection>& injections, double t) {
  HealthSample h;
  h.leak = opsFaultActive(injections, OpsFault::kLeak, t);
  if (opsFaultActive(injections, OpsFault::kBattery, t)) h.battery_v = 13.0;
  return h;
}

std::vector<std::pair<double, std::string>> injectionEvents(const std::vector<Injection>& injections, long long k, double dt) {
  std::vector<std::pair<double, std::string>> out;
  const double t = static_cast<double>(k) * dt;
  for (const Injection& in : injections) {
    const long long start = std::llround(std::ceil(in.start_s / dt - 1e-9));
    if (start == k) out.emplace_back(t, in.text + ": start");
    if (!in.permanent() && std::llround(std::ceil(in.end_s() / dt - 1e-9)) == k) out.emplace_back(t, in.text + ": end");
  }
  return out;
}

bool estopDue(const std::vector<Injection>& injections, long long k, double dt) {
  for (const Injection& in : injections) {
    if (in.ops == OpsFault::kEstop && std::llround(std::ceil(in.start_s / dt - 1e-9)) == k) return true;
  }
  return false;
}

Injection parseThrusterFailureFlag(const std::string& text, int thrusters) {
  const size_t at = text.find('@');
  char* end = nullptr;
  const long i = at == std::string::npos || at == 0 ? -1 : std::strtol(text.c_str(), &end, 10);
  const bool index_ok = at != std::string::npos && at > 0 && end == text.c_str() + at && i >= 0 && i < thrusters;
  double t = NAN;
  if (!index_ok || !number(text.substr(at + 1), &t) || t < 0) {
    throw config::ConfigError("command line --fail-thruster = '" + text + "': expected I@T with I in 0.." +
                              std::to_string(thrusters - 1) + " and T >= 0 s");
  }
  Injection in;
  in.text = "thruster:" + std::to_string(i) + "@" + text.substr(at + 1);
  in.thruster = true;
  in.thruster_index = static_cast<int>(i);
  in.start_s = t;
  return in;
}

}  // namespace holdfast::sim
