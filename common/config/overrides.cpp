#include "common/config/overrides.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "common/util/format.h"

namespace holdfast::config {

std::vector<double> parseVector(const std::string& flag, const std::string& text, int n) {
  std::vector<double> out;
  size_t pos = 0;
  while (pos <= text.size()) {
    const size_t comma = text.find(',', pos);
    const std::string item = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(item.c_str(), &end);
    // ERANGE on underflow (a subnormal such as 1e-310) is still a finite
    // number; only overflow is out of range (issue #16).
    const bool parsed = !item.empty() && end != item.c_str() && *end == '\0';
    if (parsed && errno == ERANGE && std::isinf(v)) {
      throw ConfigError("command line " + flag + " = '" + text + "': '" + item + "' is out of range for a double");
    }
    if (!parsed || !std::isfinite(v)) {
      throw ConfigError("command line " + flag + " = '" + text + "': '" + item + "' is not a finite number");
    }
    out.push_back(v);
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  if (static_cast<int>(out.size()) != n) {
    throw ConfigError("command line " + flag + " = '" + text + "': expected " + std::to_string(n) +
                      " comma-separated numbers, got " + std::to_string(out.size()));
  }
  return out;
}

namespace {

void setRepeated(google::protobuf::RepeatedField<double>* f, const std::vector<double>& v) {
  f->Clear();
  for (double x : v) f->Add(x);
}

void finite(const std::string& flag, double v) {
  if (!std::isfinite(v)) throw ConfigError("command line " + flag + " = " + formatDouble(v) + ": must be finite");
}

}  // namespace

void applyOverrides(LoadedConfig* lc, const RunOverrides& o) {
  Config& c = lc->merged;
  const std::string name = o.scenario.value_or(c.default_scenario());
  int idx = -1;
  for (int i = 0; i < c.scenario_size(); ++i) {
    if (c.scenario(i).name() == name) idx = i;
  }
  if (idx < 0) {
    std::string list;
    for (const auto& s : c.scenario()) list += (list.empty() ? "" : ", ") + s.name();
    throw ConfigError("command line --scenario = '" + name + "': no such scenario (the configuration has: " + list + ")");
  }
  c.set_default_scenario(name);
  Scenario* sc = c.mutable_scenario(idx);
  const std::string sp = "scenario[" + std::to_string(idx) + "]";
  const auto note = [&](const std::string& path, const std::string& flag) { lc->overrides.emplace_back(path, flag); };

  if (o.controller) {
    c.mutable_control()->set_controller(*o.controller);
    note("control.controller", "--controller");
  }
  if (o.feedforward) {
    c.mutable_control()->mutable_secondary_law()->set_disturbance_feedforward(*o.feedforward);
    note("control.secondary_law.disturbance_feedforward", "--feedforward");
  }
  if (o.initial) {
    setRepeated(sc->mutable_initial_eta(), parseVector("--initial", *o.initial, 6));
    setRepeated(sc->mutable_initial_nu(), std::vector<double>(6, 0.0));
    note(sp + ".initial_eta", "--initial");
  }
  if (o.setpoint) {
    setRepeated(sc->mutable_setpoint_eta(), parseVector("--setpoint", *o.setpoint, 6));
    note(sp + ".setpoint_eta", "--setpoint");
  }
  if (o.disturbance) {
    sc->mutable_disturbance()->set_kind("constant");
    setRepeated(sc->mutable_disturbance()->mutable_force_inertial(), parseVector("--disturbance", *o.disturbance, 6));
    note(sp + ".disturbance", "--disturbance");
  }
  if (o.mass_scale) {
    finite("--mass-scale", *o.mass_scale);
    sc->set_mass_scale(*o.mass_scale);
    note(sp + ".mass_scale", "--mass-scale");
  }
  if (o.damping_scale) {
    finite("--damping-scale", *o.damping_scale);
    sc->set_damping_scale(*o.damping_scale);
    note(sp + ".damping_scale", "--damping-scale");
  }
  if (o.duration_s) {
    finite("--duration", *o.duration_s);
    sc->set_duration_s(*o.duration_s);
    note(sp + ".duration_s", "--duration");
  }
  if (o.seed) {
    if (*o.seed < 0) throw ConfigError("command line --seed = " + std::to_string(*o.seed) + ": must be >= 0");
    sc->mutable_disturbance()->set_seed(static_cast<unsigned long long>(*o.seed));
    note(sp + ".disturbance.seed", "--seed");
    if (c.has_sensors()) {
      c.mutable_sensors()->set_seed(static_cast<unsigned long long>(*o.seed));
      note("sensors.seed", "--seed");
    }
  }
  if (o.deadline_ms) {
    finite("--deadline-ms", *o.deadline_ms);
    c.mutable_control()->mutable_mpc()->set_deadline_s(*o.deadline_ms / 1e3);
    note("control.mpc.deadline_s", "--deadline-ms");
  }
  if (o.horizon) {
    c.mutable_control()->mutable_mpc()->set_horizon(*o.horizon);
    note("control.mpc.horizon", "--horizon");
  }
  if (o.sensors) {
    if (*o.sensors != "ideal" && *o.sensors != "realistic") {
      throw ConfigError("command line --sensors = '" + *o.sensors + "': must be ideal or realistic");
    }
    if (*o.sensors == "realistic" && !c.sensors().has_realistic()) {
      throw ConfigError("command line --sensors = 'realistic': this configuration has no sensors.realistic {}");
    }
    c.mutable_sensors()->set_suite(*o.sensors);
    note("sensors.suite", "--sensors");
  }
  if (o.thrusters) {
    if (*o.thrusters != "ideal" && *o.thrusters != "t200") {
      throw ConfigError("command line --thrusters = '" + *o.thrusters + "': must be ideal or t200");
    }
    if (*o.thrusters == "t200" && !c.actuation().has_t200()) {
      throw ConfigError("command line --thrusters = 't200': this configuration has no actuation.t200 {}");
    }
    c.mutable_actuation()->set_thrusters(*o.thrusters);
    note("actuation.thrusters", "--thrusters");
  }
  validate(*lc);
}

LoadedConfig loadForRun(const std::string& config_file, const std::string& profile, const RunOverrides& o) {
  LoadedConfig lc = loadConfig(config_file.empty() ? profilePath(profile.empty() ? "sasuv6" : profile) : config_file);
  applyOverrides(&lc, o);
  return lc;
}

}  // namespace holdfast::config
