#include "common/config/setup.h"

#include "common/util/format.h"

namespace holdfast::config {

namespace {

model::Vec6 vec6(const google::protobuf::RepeatedField<double>& r) {
  model::Vec6 v = model::Vec6::Zero();
  for (int i = 0; i < 6 && i < r.size(); ++i) v(i) = r.Get(i);
  return v;
}

model::Vec3 vec3(const google::protobuf::RepeatedField<double>& r) {
  model::Vec3 v = model::Vec3::Zero();
  for (int i = 0; i < 3 && i < r.size(); ++i) v(i) = r.Get(i);
  return v;
}

nav::Mount mountOf(const Mount& m) {
  nav::Mount out;
  out.position_m = vec3(m.position_m());
  const model::Vec3 rpy = vec3(m.rotation_rpy_rad());
  out.rotation = model::rotation(rpy(0), rpy(1), rpy(2));
  return out;
}

}  // namespace

model::VehicleParams nominalVehicle(const Config& c) {
  const Vehicle& v = c.vehicle();
  model::VehicleParams p;
  p.inertia = vec6(v.inertia());
  p.linear_drag = vec6(v.linear_drag());        // magnitudes (paper E1), checked >= 0 at load
  p.quadratic_drag = vec6(v.quadratic_drag());
  p.weight_n = v.weight_n();
  p.buoyancy_n = v.buoyancy_n();
  p.cg_m = vec3(v.center_of_gravity_m());
  p.cb_m = vec3(v.center_of_buoyancy_m());
  p.restoring_forces = c.plant().restoring_forces();
  p.kinematics = model::Kinematics::kFull;
  return p;
}

model::VehicleParams controllerModel(const Config& c) {
  model::VehicleParams p = nominalVehicle(c);
  p.restoring_forces = c.control().model_restoring_forces();
  p.kinematics = c.control().prediction_kinematics() == "simplified" ? model::Kinematics::kSimplified
                                                                     : model::Kinematics::kFull;
  return p;
}

model::VehicleParams plantVehicle(const Config& c, const ScenarioSpec& s) {
  model::VehicleParams p = nominalVehicle(c).scaled(s.mass_scale, s.damping_scale);
  if (c.plant().free_surface()) p.free_surface_radius_m = c.vehicle().radius_m();
  return p;
}

Actuators actuators(const Config& c) {
  const Actuation& a = c.actuation();
  Actuators out;
  if (a.has_matrix()) {
    const int n = a.matrix().columns();
    out.allocation.resize(6, n);
    for (int r = 0; r < 6; ++r) {
      for (int k = 0; k < n; ++k) out.allocation(r, k) = a.matrix().row_major(r * n + k);
    }
    for (int k = 0; k < n; ++k) {
      std::string name("T");
      name += std::to_string(k + 1);
      out.names.push_back(std::move(name));
    }
    out.from_geometry = false;
  } else {
    std::vector<model::ThrusterGeometry> geo;
    for (const auto& t : a.geometry().thruster()) {
      const model::Vec3 pos = t.position_m_size() > 0 ? vec3(t.position_m())
                                                      : model::Vec3(vec3(t.position_arms()) * c.vehicle().arm_m());
      geo.push_back({t.name(), pos, vec3(t.direction())});
      out.names.push_back(t.name());
    }
    out.allocation = model::allocationFromGeometry(geo);  // paper E4
  }
  out.max_thrust_n = a.max_thrust_n();
  out.slew_rate_n_per_s = a.slew_rate_n_per_s();
  out.rank_tolerance = a.rank_tolerance();
  out.command_timeout_s = a.command_timeout_s();
  const int n = out.count();
  out.lower_n = model::ThrustVec::Constant(n, -out.max_thrust_n);
  out.upper_n = model::ThrustVec::Constant(n, out.max_thrust_n);
  if (a.thrusters() == "t200") {
    if (!a.has_t200()) throw ConfigError("actuation.thrusters = \"t200\": actuation.t200 {} is not set");
    const ThrusterModel& t = a.t200();
    for (int i = 0; i < n; ++i) {
      model::ThrusterSpec spec;
      spec.curve.esc_us.assign(t.curve_esc_us().begin(), t.curve_esc_us().end());
      spec.curve.thrust_n.assign(t.curve_thrust_n().begin(), t.curve_thrust_n().end());
      spec.esc_min_us = t.esc_min_us();
      spec.esc_neutral_us = t.esc_neutral_us();
      spec.esc_max_us = t.esc_max_us();
      spec.time_constant_s = t.time_constant_s();
      if (a.has_geometry() && i < a.geometry().thruster_size() && a.geometry().thruster(i).has_esc_direction()) {
        spec.direction = a.geometry().thruster(i).esc_direction();
      }
      if (const std::string why = spec.problem(); !why.empty()) {
        throw ConfigError("actuation.t200 (thruster " + out.names[static_cast<size_t>(i)] + "): " + why);
      }
      out.lower_n(i) = spec.maxReverseN();
      out.upper_n(i) = spec.maxForwardN();
      out.esc.push_back(std::move(spec));
    }
  }
  return out;
}

control::AllocatorOptions allocatorOptions(const Config& c) {
  const Actuators act = actuators(c);
  control::AllocatorOptions o;
  o.s = act.allocation;
  o.u_max = act.max_thrust_n;
  o.slew_rate_n_per_s = act.slew_rate_n_per_s;
  o.sample_period_s = c.control().sample_period_s();
  o.lower_n = act.lower_n;
  o.upper_n = act.upper_n;
  o.esc = act.esc;
  return o;
}

bool realisticSensors(const Config& c) { return c.has_sensors() && c.sensors().suite() == "realistic"; }

std::string sensorSuiteName(const Config& c) { return realisticSensors(c) ? "realistic" : "ideal"; }

const std::string& mpcSolverName(const Config& c) {
  const Mpc& m = c.control().mpc();
  return realisticSensors(c) && m.has_realistic_solver() ? m.realistic_solver() : m.solver();
}

nav::SensorSuite sensorSuite(const Config& c) {
  if (!c.sensors().has_realistic()) throw ConfigError("sensors.suite = \"realistic\": sensors.realistic {} is not set");
  const SensorSuite& r = c.sensors().realistic();
  nav::SensorSuite s;
  s.name = "realistic";
  // Its own stream: the same --seed also seeds the disturbance generator.
  s.seed = (c.sensors().has_seed() ? c.sensors().seed() : 1) * 2654435761ull + 0x5E45ull;
  s.imu.rate_hz = r.imu().rate_hz();
  s.imu.gyro_noise_density = r.imu().gyro_noise_density();
  s.imu.gyro_bias_walk_density = r.imu().gyro_bias_walk_density();
  s.imu.gyro_bias_rad_s = r.imu().gyro_bias_rad_s();
  s.imu.accel_noise_density = r.imu().accel_noise_density();
  s.imu.accel_bias_m_s2 = r.imu().accel_bias_m_s2();
  s.imu.mount = mountOf(r.imu().mount());
  s.attitude.rate_hz = r.attitude().rate_hz();
  s.attitude.roll_pitch_sigma_rad = r.attitude().roll_pitch_sigma_rad();
  s.attitude.heading_sigma_rad = r.attitude().heading_sigma_rad();
  s.attitude.heading_bias_rad = r.attitude().heading_bias_rad();
  s.attitude.mount = mountOf(r.attitude().mount());
  s.depth.rate_hz = r.depth().rate_hz();
  s.depth.sigma_m = r.depth().sigma_m();
  s.depth.resolution_m = r.depth().resolution_m();
  s.depth.water_density_kg_m3 = r.depth().water_density_kg_m3();
  s.depth.surface_pressure_pa = r.depth().surface_pressure_pa();
  s.depth.mount = mountOf(r.depth().mount());
  s.dvl.rate_hz = r.dvl().rate_hz();
  s.dvl.sigma_m_s = r.dvl().sigma_m_s();
  s.dvl.scale_error = r.dvl().scale_error();
  s.dvl.min_altitude_m = r.dvl().min_altitude_m();
  s.dvl.max_altitude_m = r.dvl().max_altitude_m();
  s.dvl.delay_s = r.dvl().delay_s();
  s.dvl.bottom_depth_m = r.dvl().bottom_depth_m();
  s.dvl.mount = mountOf(r.dvl().mount());
  s.fix.rate_hz = r.fix().rate_hz();
  s.fix.sigma_m = r.fix().sigma_m();
  s.fix.gm_sigma_m = r.fix().gm_sigma_m();
  s.fix.gm_time_constant_s = r.fix().gm_time_constant_s();
  s.fix.latency_s = r.fix().latency_s();
  s.fix.outlier_probability = r.fix().outlier_probability();
  s.fix.outlier_m = r.fix().outlier_m();
  s.fix.mount = mountOf(r.fix().mount());
  if (const std::string why = nav::suiteProblem(s, c.plant().internal_step_s()); !why.empty()) {
    throw ConfigError("sensors.realistic." + why);
  }
  return s;
}

nav::FilterOptions filterOptions(const Config& c) {
  const nav::SensorSuite s = sensorSuite(c);
  nav::FilterOptions o;
  o.imu_rate_hz = s.imu.rate_hz;
  o.gyro_noise_density = s.imu.gyro_noise_density;
  o.gyro_bias_walk_density = s.imu.gyro_bias_walk_density;
  o.accel_noise_density = s.imu.accel_noise_density;
  o.roll_pitch_sigma_rad = s.attitude.roll_pitch_sigma_rad;
  o.heading_sigma_rad = s.attitude.heading_sigma_rad;
  o.depth_sigma_m = s.depth.sigma_m;
  o.depth_resolution_m = s.depth.resolution_m;
  o.fix_sigma_m = s.fix.sigma_m;
  o.fix_gm_sigma_m = s.fix.gm_sigma_m;
  o.fix_gm_time_constant_s = s.fix.gm_time_constant_s;
  o.imu = s.imu.mount;
  o.attitude = s.attitude.mount;
  o.depth = s.depth.mount;
  o.dvl = s.dvl.mount;
  o.fix = s.fix.mount;
  if (!c.has_navigation()) throw ConfigError("sensors.suite = \"realistic\": navigation {} is not set");
  const Navigation& n = c.navigation();
  o.accel_bias_walk_density = n.accel_bias_walk_density();
  o.heading_bias_sigma_rad = n.heading_bias_sigma_rad();
  o.initial_velocity_sigma_m_s = n.initial_velocity_sigma_m_s();
  o.initial_gyro_bias_sigma_rad_s = n.initial_gyro_bias_sigma_rad_s();
  o.initial_accel_bias_sigma_m_s2 = n.initial_accel_bias_sigma_m_s2();
  o.dvl_sigma_floor_m_s = n.dvl_sigma_floor_m_s();
  o.gate_probability = n.gate_probability();
  for (int i = 0; i < nav::kSensorKinds; ++i) o.stale_after_s[static_cast<size_t>(i)] = n.stale_after_s(i);
  o.history_s = n.history_s();
  o.max_horizontal_sigma_m = n.max_horizontal_sigma_m();
  return o;
}

control::PidGains pidGains(const Config& c) {
  const SecondaryLaw& s = c.control().secondary_law();
  if (s.gains() == "paper") {
    return control::PidGains{vec6(s.kp()), vec6(s.kd()), vec6(s.ki())};
  }
  return control::scaledGains(nominalVehicle(c).inertia, vec6(s.natural_frequency_rad_s()),
                              vec6(s.damping_ratio()), vec6(s.integral_rate()));
}

control::ControllerOptions controllerOptions(const Config& c) {
  control::ControllerOptions o;
  if (!control::parseControllerKind(c.control().controller(), &o.kind)) {
    throw ConfigError("control.controller = " + quoteValue(c.control().controller()) + ": unknown controller");
  }
  const Actuators act = actuators(c);
  o.model = controllerModel(c);
  o.s = act.allocation;
  o.u_max = act.max_thrust_n;
  o.lower_n = act.lower_n;
  o.upper_n = act.upper_n;
  o.sample_period_s = c.control().sample_period_s();
  const SecondaryLaw& law = c.control().secondary_law();
  o.law.gains = pidGains(c);
  o.law.integral_limit = vec6(law.integral_limit());
  o.law.integral_zone = vec6(law.integral_zone());
  if (!control::parseFeedforward(law.disturbance_feedforward(), &o.feedforward)) {
    throw ConfigError("control.secondary_law.disturbance_feedforward = " + quoteValue(law.disturbance_feedforward()) +
                      ": unknown");
  }
  o.observer_bandwidth_rad_s = law.observer_bandwidth_rad_s();
  const Mpc& m = c.control().mpc();
  o.mpc.horizon = m.horizon();
  o.mpc.sample_period_s = o.sample_period_s;
  o.mpc.substeps = m.prediction_substeps();
  for (int i = 0; i < 12; ++i) {
    o.mpc.state_weight(i) = m.state_weight(i);
    o.mpc.terminal_weight(i) = m.terminal_weight(i);
  }
  o.mpc.input_weight = realisticSensors(c) && m.has_realistic_input_weight() ? m.realistic_input_weight() : m.input_weight();
  o.mpc.terminal_cost_to_go = m.terminal_cost() == "secondary_law";
  o.mpc.terminal_factor = control::terminalCostToGo(o.model.inertia, o.model.linear_drag, o.law.gains.kp,
                                                    o.law.gains.kd, o.mpc.state_weight);
  o.mpc.bounds = m.bound_handling() == "ceres_bounds" ? control::BoundHandling::kCeresBounds
                 : m.bound_handling() == "saturation" ? control::BoundHandling::kSaturation
                                                      : control::BoundHandling::kPenalty;
  o.mpc.bound_penalty_weight = m.bound_penalty_weight();
  o.mpc.bound_backoff_n = m.bound_backoff_n();
  o.mpc.contraction_penalty_weight = m.contraction_penalty_weight();
  o.mpc.contraction_backoff_n = m.contraction_backoff_n();
  o.mpc.contraction_smoothing_n = m.contraction_smoothing_n();
  o.mpc.contraction_tolerance_w = m.contraction_tolerance_w();
  o.mpc.contraction_form = m.contraction_form() == "per_axis" ? control::ContractionForm::kPerAxis : control::ContractionForm::kScalar;
  o.mpc.derivatives = m.derivatives() == "autodiff" ? control::Derivatives::kAutodiff
                                                    : control::Derivatives::kAnalytic;
  o.mpc.max_iterations = m.max_iterations();
  o.mpc.max_solver_time_s = m.max_solver_time_s();
  o.mpc.function_tolerance = realisticSensors(c) && m.has_realistic_function_tolerance() ? m.realistic_function_tolerance()
                                                                                        : m.function_tolerance();
  o.mpc.normal_cholesky = m.linear_solver() == "dense_normal_cholesky";
  const std::string& solver = mpcSolverName(c);
  o.mpc.backend = solver == "problem"      ? control::SolverBackend::kProblem
                  : solver == "riccati"    ? control::SolverBackend::kRiccati
                  : solver == "riccati_qp" ? control::SolverBackend::kRiccatiQp
                                           : control::SolverBackend::kTiny;
  o.mpc.initial_trust_region_radius = m.initial_trust_region_radius();
  o.deadline_s = m.deadline_s();
  if (m.model_thruster_lag() && !act.esc.empty()) o.mpc.thruster_time_constant_s = act.esc.front().time_constant_s;
  o.solve_time_model.iteration_s = m.modelled_iteration_s();
  o.solve_time_model.size_exponent = m.modelled_size_exponent();
  o.mpc_integral_disturbance = m.integral_disturbance();
  return o;
}

control::DeadlineClock lockstepDeadlineClock(const Config& c) {
  return c.control().mpc().lockstep_deadline() == "wall" ? control::DeadlineClock::kWall
                                                         : control::DeadlineClock::kModelled;
}

std::vector<std::string> scenarioNames(const Config& c) {
  std::vector<std::string> names;
  for (const auto& s : c.scenario()) names.push_back(s.name());
  return names;
}

ScenarioSpec scenario(const Config& c, const std::string& name) {
  const std::string want = name.empty() ? c.default_scenario() : name;
  for (const auto& s : c.scenario()) {
    if (s.name() != want) continue;
    ScenarioSpec out;
    out.name = s.name();
    out.description = s.description();
    out.initial_eta = vec6(s.initial_eta());
    out.initial_nu = vec6(s.initial_nu());
    out.setpoint_eta = vec6(s.setpoint_eta());
    out.mass_scale = s.mass_scale();
    out.damping_scale = s.damping_scale();
    out.duration_s = s.duration_s();
    out.paper_lbmpc_settle_s = s.paper_lbmpc_settle_s();
    out.paper_others_settle = s.paper_others_settle();
    const Disturbance& d = s.disturbance();
    out.disturbance.kind = d.kind();
    out.disturbance.mean = vec6(d.force_inertial());
    out.disturbance.gm_sigma = vec6(d.gm_sigma());
    out.disturbance.gm_time_constant_s = d.has_gm_time_constant_s() ? d.gm_time_constant_s() : 1.0;
    out.disturbance.sin_amplitude = vec6(d.sin_amplitude());
    out.disturbance.sin_period_s = d.has_sin_period_s() ? d.sin_period_s() : 1.0;
    out.disturbance.seed = d.has_seed() ? d.seed() : 1;
    return out;
  }
  std::string list;
  for (const auto& n : scenarioNames(c)) list += (list.empty() ? "" : ", ") + n;
  throw ConfigError("scenario " + quoteValue(want) + " does not exist; the configuration has: " + list);
}

ops::OperationsSpec operations(const Config& c) {
  const Operations& o = c.operations();
  ops::OperationsSpec s;
  s.telemetry_rate_hz = o.telemetry_rate_hz();
  s.link_status_rate_hz = o.link_status_rate_hz();
  s.setpoint_lifetime_s = o.setpoint_lifetime_s();
  for (int i = 0; i < 3; ++i) {
    s.setpoint_min_m(i) = o.setpoint_min_m(i);
    s.setpoint_max_m(i) = o.setpoint_max_m(i);
    if (s.setpoint_min_m(i) > s.setpoint_max_m(i)) {
      throw ConfigError("operations.setpoint_min_m[" + std::to_string(i) + "] = " + std::to_string(s.setpoint_min_m(i)) +
                        " is above operations.setpoint_max_m[" + std::to_string(i) + "] = " +
                        std::to_string(s.setpoint_max_m(i)) + ": the setpoint box is empty");
    }
  }
  s.setpoint_max_tilt_rad = o.setpoint_max_tilt_rad();
  s.setpoint_ack_timeout_s = o.setpoint_ack_timeout_s();
  s.link_timeout_s = o.link_timeout_s();
  return s;
}

ops::ReferenceLimits guidance(const Config& c) {
  ops::ReferenceLimits r;
  if (!c.has_guidance()) return r;
  const Guidance& g = c.guidance();
  r.enabled = g.enabled();
  r.natural_frequency = vec6(g.natural_frequency_rad_s());
  r.max_speed = vec6(g.max_speed());
  r.max_accel = vec6(g.max_accel());
  return r;
}

ops::VehicleOpsSpec vehicleOps(const Config& c) {
  ops::VehicleOpsSpec v;
  v.failsafe = failsafe(c);
  v.operations = operations(c);
  v.reference = guidance(c);
  v.auto_arm = !c.operations().has_start_armed() || c.operations().start_armed();
  if (c.has_failsafe()) {
    const Failsafe& f = c.failsafe();
    v.depth_limit_m = f.depth_limit_m();
    v.geofence_min_m = vec3(f.geofence_min_m());
    v.geofence_max_m = vec3(f.geofence_max_m());
    v.goto_pose = vec6(f.goto_pose());
    v.surface_rate_m_s = f.surface_rate_m_s();
    v.battery_min_v = f.battery_min_v();
  }
  return v;
}

ops::FailsafeSpec failsafe(const Config& c) {
  ops::FailsafeSpec s;
  if (!c.has_failsafe()) return s;
  const Failsafe& f = c.failsafe();
  const FailsafeRule* rules[ops::kTriggerCount] = {&f.link(), &f.nav(), &f.depth(), &f.geofence(), &f.leak(), &f.battery()};
  for (int i = 0; i < ops::kTriggerCount; ++i) {
    ops::FailsafeRule& r = s.rules[static_cast<size_t>(i)];
    r.enabled = rules[i]->enabled();
    r.timeout_s = rules[i]->timeout_s();
    if (!ops::parseAction(rules[i]->action(), &r.action)) {
      throw ConfigError(std::string("failsafe.") + ops::triggerName(static_cast<ops::Trigger>(i)) + ".action = " +
                        quoteValue(rules[i]->action()) + " is not one of hold, goto, surface, disarm");
    }
  }
  for (int i = 0; i < 3; ++i) {
    if (f.geofence_min_m(i) > f.geofence_max_m(i)) {
      throw ConfigError("failsafe.geofence_min_m[" + std::to_string(i) + "] = " + std::to_string(f.geofence_min_m(i)) +
                        " is above failsafe.geofence_max_m[" + std::to_string(i) + "] = " +
                        std::to_string(f.geofence_max_m(i)) + ": the geofence is empty");
    }
  }
  return s;
}

}  // namespace holdfast::config
