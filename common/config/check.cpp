#include "common/config/check.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/model/bounds.h"
#include "common/util/format.h"
#include "common/util/json.h"

namespace holdfast::config {

namespace {

std::string num(double v) {
  std::ostringstream o;
  o.precision(4);
  o << v;
  return o.str();
}

}  // namespace

ConfigCheck checkConfig(const LoadedConfig& loaded, const std::string& scenario_name) {
  const Config& c = loaded.merged;
  ConfigCheck r;
  r.file = loaded.file();
  const ScenarioSpec sc = scenario(c, scenario_name);
  r.scenario = sc.name;
  for (const auto& s : c.scenario()) {
    if (s.name() == sc.name) r.work = runWork(c, s);
  }
  const Actuators act = actuators(c);
  (void)operations(c);  // throws on an empty setpoint box
  r.thrusters = act.count();
  r.allocation_from_geometry = act.from_geometry;
  r.u_max = act.max_thrust_n;
  r.sensors = sensorSuiteName(c);
  r.thrust_model = act.thrusterModel();
  {
    JsonWriter j;
    std::ostringstream t;
    j.beginObject();
    j.field("sensors", r.sensors).field("thrust_model", r.thrust_model);
    j.key("thrust_min_n").array(std::vector<double>(act.lower_n.data(), act.lower_n.data() + act.lower_n.size()));
    j.key("thrust_max_n").array(std::vector<double>(act.upper_n.data(), act.upper_n.data() + act.upper_n.size()));
    t << "sensors:    " << r.sensors << "; thrusters: " << r.thrust_model << ", thrust per thruster "
      << act.lower_n.minCoeff() << " .. " << act.upper_n.maxCoeff() << " N";
    if (act.t200()) t << ", response " << act.esc.front().time_constant_s << " s, ESC " << act.esc.front().esc_min_us << " / "
                      << act.esc.front().esc_neutral_us << " / " << act.esc.front().esc_max_us << " us";
    t << "\n";
    if (realisticSensors(c)) {
      const nav::SensorSuite ss = sensorSuite(c);  // throws on a rate or latency the plant cannot give
      const nav::FilterOptions fo = filterOptions(c);
      j.key("imu").beginObject().field("rate_hz", ss.imu.rate_hz).field("gyro_noise_density", ss.imu.gyro_noise_density)
          .field("gyro_sigma_per_sample_rad_s", ss.imu.gyro_noise_density * std::sqrt(ss.imu.rate_hz))
          .field("gyro_bias_walk_density", ss.imu.gyro_bias_walk_density).field("gyro_bias_rad_s", ss.imu.gyro_bias_rad_s)
          .field("accel_noise_density", ss.imu.accel_noise_density)
          .field("accel_sigma_per_sample_m_s2", ss.imu.accel_noise_density * std::sqrt(ss.imu.rate_hz))
          .field("accel_bias_m_s2", ss.imu.accel_bias_m_s2).endObject();
      j.key("attitude").beginObject().field("rate_hz", ss.attitude.rate_hz).field("roll_pitch_sigma_rad", ss.attitude.roll_pitch_sigma_rad)
          .field("heading_sigma_rad", ss.attitude.heading_sigma_rad).field("heading_bias_rad", ss.attitude.heading_bias_rad).endObject();
      j.key("depth").beginObject().field("rate_hz", ss.depth.rate_hz).field("sigma_m", ss.depth.sigma_m)
          .field("resolution_m", ss.depth.resolution_m).endObject();
      j.key("dvl").beginObject().field("rate_hz", ss.dvl.rate_hz).field("sigma_m_s", ss.dvl.sigma_m_s)
          .field("scale_error", ss.dvl.scale_error).field("delay_s", ss.dvl.delay_s)
          .field("min_altitude_m", ss.dvl.min_altitude_m).field("max_altitude_m", ss.dvl.max_altitude_m)
          .field("altitude_at_start_m", ss.dvl.bottom_depth_m - sc.initial_eta(2)).endObject();
      j.key("fix").beginObject().field("rate_hz", ss.fix.rate_hz).field("sigma_m", ss.fix.sigma_m).field("gm_sigma_m", ss.fix.gm_sigma_m)
          .field("gm_time_constant_s", ss.fix.gm_time_constant_s).field("latency_s", ss.fix.latency_s)
          .field("outlier_probability", ss.fix.outlier_probability).field("outlier_m", ss.fix.outlier_m).endObject();
      j.key("filter").beginObject().field("error_states", static_cast<long long>(nav::kErrorStates))
          .field("gate_probability", fo.gate_probability)
          .field("gate_chi2_1d", nav::chiSquareGate(1, fo.gate_probability)).field("gate_chi2_2d", nav::chiSquareGate(2, fo.gate_probability))
          .field("gate_chi2_3d", nav::chiSquareGate(3, fo.gate_probability));
      j.key("stale_after_s").array(std::vector<double>(fo.stale_after_s.begin(), fo.stale_after_s.end()));
      j.field("history_s", fo.history_s).field("max_horizontal_sigma_m", fo.max_horizontal_sigma_m).endObject();
      t << "            IMU " << ss.imu.rate_hz << " Hz (gyro " << ss.imu.gyro_noise_density << " rad/s/sqrt(Hz), accel "
        << ss.imu.accel_noise_density << " m/s^2/sqrt(Hz)); attitude " << ss.attitude.rate_hz << " Hz (heading sigma "
        << ss.attitude.heading_sigma_rad << " rad, bias " << ss.attitude.heading_bias_rad << " rad); depth " << ss.depth.rate_hz
        << " Hz (" << ss.depth.sigma_m << " m); DVL " << ss.dvl.rate_hz << " Hz (" << ss.dvl.sigma_m_s << " m/s, "
        << ss.dvl.delay_s << " s late); fix " << ss.fix.rate_hz << " Hz (" << ss.fix.sigma_m << " m + GM " << ss.fix.gm_sigma_m
        << " m, " << ss.fix.latency_s << " s late, " << ss.fix.outlier_probability * 100 << " % outliers)\n";
      t << "            filter: " << nav::kErrorStates << " error states, NIS gate " << fo.gate_probability
        << ", history " << fo.history_s << " s, unhealthy above " << fo.max_horizontal_sigma_m << " m horizontal sigma\n";
    }
    j.endObject();
    r.navigation_json = j.str();
    r.navigation_text = t.str();
  }

  const model::AllocationAnalysis an = model::analyseAllocation(act.allocation, act.rank_tolerance);
  r.rank_s = an.rank;
  r.rank_sst = an.rank_sst;
  r.singular_values = an.singular_values;
  r.condition_number = an.condition_number;
  r.pinv = an.pinv;
  r.j_plus = an.j_plus;
  r.tau_max = r.j_plus > 0.0 ? r.u_max / r.j_plus : 0.0;  // (27) with equality
  r.max_axis_force = model::maxAxisForce(act.allocation, act.max_thrust_n);
  if (r.rank_sst < 6) {
    r.problems.push_back("P-5 fails: S S^T has rank " + std::to_string(r.rank_sst) +
                         " < 6, so S^+ = S^T (S S^T)^-1 (26) does not exist and " +
                         std::to_string(6 - r.rank_s) + " direction(s) of generalised force " +
                         "cannot be produced (paper E4)");
  }

  const model::VehicleParams plant = plantVehicle(c, sc);
  model::VehicleParams physical = plant;
  physical.restoring_forces = true;
  r.plant_restoring_forces = plant.restoring_forces;
  r.g_bar = model::restoringBound(plant).maxCoeff();
  r.g_bar_physical = model::restoringBound(physical).maxCoeff();
  if (!(r.tau_max > r.g_bar)) {
    r.problems.push_back("Assumption 2 fails: tau_max = " + num(r.tau_max) + " N <= g_bar = " +
                         num(r.g_bar) + " N (30)");
  }
  if (!r.plant_restoring_forces && r.g_bar_physical >= r.tau_max) {
    r.notes.push_back("restoring forces are off (as in the paper); with them on, g_bar = " +
                      num(r.g_bar_physical) + " N would exceed tau_max = " + num(r.tau_max) +
                      " N (paper E10)");
  }

  r.gains = pidGains(c);
  r.gain_mode = c.control().secondary_law().gains();
  r.kp_bar = r.gains.kp.maxCoeff();
  r.kd_bar = r.gains.kd.maxCoeff();
  r.ki_bar = r.gains.ki.maxCoeff();
  const double s2 = std::sqrt(2.0), s3 = std::sqrt(3.0);
  r.theorem1_lhs = r.kp_bar + s2 * r.kd_bar + r.ki_bar;
  r.theorem1_rhs = (r.tau_max - r.g_bar) / s2;
  r.theorem1_margin = r.theorem1_rhs - r.theorem1_lhs;
  r.theorem1_lhs_3d = r.kp_bar + s3 * r.kd_bar + r.ki_bar;  // ||R||_inf <= sqrt(3) in 3D (E13)
  r.theorem1_rhs_3d = (r.tau_max - r.g_bar) / s3;
  r.theorem1_margin_3d = r.theorem1_rhs_3d - r.theorem1_lhs_3d;
  r.roa_radius = r.theorem1_lhs > 0.0 ? std::max(0.0, r.tau_max - r.g_bar) / (s2 * r.theorem1_lhs) : 0.0;
  r.roa_radius_3d =
      r.theorem1_lhs_3d > 0.0 ? std::max(0.0, r.tau_max - r.g_bar) / (s3 * r.theorem1_lhs_3d) : 0.0;
  model::State err;
  err << model::poseError(sc.initial_eta, sc.setpoint_eta), sc.initial_nu;
  r.start_error_norm = err.norm();
  r.start_inside_roa = r.start_error_norm <= r.roa_radius;

  // External constant forces at the start attitude, inertial frame: the
  // scenario's mean current minus the restoring force (g is on the left of (11)).
  const model::Mat3 r0 = model::rotation(sc.initial_eta(3), sc.initial_eta(4), sc.initial_eta(5));
  const model::Vec6 g0 = model::restoringForce<double>(plant, sc.initial_eta);
  model::Vec6 ext;
  ext << sc.disturbance.mean.head<3>() - r0 * g0.head<3>(), sc.disturbance.mean.tail<3>() - r0 * g0.tail<3>();
  r.external_force = ext;
  r.external_force_body << r0.transpose() * ext.head<3>(), r0.transpose() * ext.tail<3>();

  // (a) per axis, rest to rest, no turning, at the start attitude: the force
  // an inertial axis gets from the thrusters, the inertia and drag of the body
  // axis most aligned with it, and the external force along the motion.
  const model::AllocMatrix rs = (model::Mat6() << r0, model::Mat3::Zero(), model::Mat3::Zero(), r0).finished() *
                                act.allocation;
  for (int i = 0; i < 6; ++i) {
    r.axis_distance(i) = std::abs(err(i));
    const int block = i < 3 ? 0 : 3;
    Eigen::Index body = 0;
    r0.row(i % 3).cwiseAbs().maxCoeff(&body);
    const int b = i < 3 ? static_cast<int>(body) + block : i;  // rotations: the body axis itself
    const double force = i < 3 ? act.max_thrust_n * rs.row(i).cwiseAbs().sum() : r.max_axis_force(i);
    const double dir = err(i) > 0 ? -1.0 : 1.0;  // travel towards the setpoint
    const model::Axis1D ax{force, plant.inertia(b), plant.linear_drag(b), plant.quadratic_drag(b), dir * ext(i)};
    r.min_time_axis_s(i) = model::minTimeRestToRest(r.axis_distance(i), ax);
  }
  r.min_time_bound_s = r.min_time_axis_s.maxCoeff();
  // (b) turning allowed: best force direction plus all of the external force,
  // least inertia, least drag (the quadratic coefficient over sqrt 3).
  r.translation_distance_m = err.head<3>().norm();
  r.max_translational_force_n = model::maxNormOverBox(act.allocation.topRows<3>(), act.max_thrust_n);
  const model::Axis1D best{r.max_translational_force_n + ext.head<3>().norm(), plant.inertia.head<3>().minCoeff(),
                           plant.linear_drag.head<3>().minCoeff(), plant.quadratic_drag.head<3>().minCoeff() / s3,
                           0.0};
  r.lower_bound_turning_s = model::minTimeRestToRest(r.translation_distance_m, best);
  return r;
}

namespace {

std::string vec(const model::Vec6& v, int prec = 4) {
  std::ostringstream o;
  o.precision(prec);
  o << "[";
  for (int i = 0; i < 6; ++i) o << (i ? ", " : "") << v(i);
  o << "]";
  return o.str();
}

}  // namespace

std::string toText(const ConfigCheck& r) {
  std::ostringstream o;
  o.precision(4);
  const char* axes[6] = {"surge", "sway", "heave", "roll", "pitch", "yaw"};
  o << "config:     " << r.file << "\n";
  o << "scenario:   " << r.scenario << "\n";
  o << r.navigation_text;
  o << "thrusters:  " << r.thrusters << (r.allocation_from_geometry ? " (S computed from geometry)"
                                                                     : " (S given literally)")
    << ", |u| <= " << r.u_max << " N\n\n";
  o << "Allocation (P-5, (26)-(28))\n";
  o << "  rank S = " << r.rank_s << ", rank S S^T = " << r.rank_sst << "  -> P-5 "
    << (r.rank_sst == 6 ? "holds" : "FAILS") << "\n";
  o << "  singular values of S: [";
  for (size_t i = 0; i < r.singular_values.size(); ++i) {
    o << (i ? ", " : "") << r.singular_values[i];
  }
  o << "]  condition number " << (std::isfinite(r.condition_number) ? num(r.condition_number) : "inf")
    << "\n";
  o << "  per-axis maximum generalised force (u_max * sum_j |S_ij|):\n";
  for (int i = 0; i < 6; ++i) {
    o << "    " << axes[i] << ": " << r.max_axis_force(i) << (i < 3 ? " N" : " N m") << "\n";
  }
  o << "  J+ = ||S^+||_inf = " << r.j_plus << ", tau_max = u_max / J+ = " << r.tau_max << "\n\n";
  o << "Restoring forces (Assumption 2, (30))\n";
  o << "  plant restoring forces " << (r.plant_restoring_forces ? "on" : "off (as in the paper)")
    << ": g_bar = " << r.g_bar << " (physical g_bar = " << r.g_bar_physical << ")  -> "
    << (r.tau_max > r.g_bar ? "holds" : "FAILS") << "\n\n";
  o << "Secondary-law gains (" << r.gain_mode << ")\n";
  o << "  Kp = " << vec(r.gains.kp) << "\n  Kd = " << vec(r.gains.kd) << "\n  Ki = " << vec(r.gains.ki)
    << "\n";
  o << "Theorem 1 (31): kp + sqrt2 kd + ki = " << r.theorem1_lhs << " <= (tau_max - g_bar)/sqrt2 = "
    << r.theorem1_rhs << "  margin " << r.theorem1_margin << (r.theorem1_margin >= 0 ? " (holds)" : " (violated)")
    << "\n";
  o << "  3D form (sqrt3, paper E13): " << r.theorem1_lhs_3d << " <= " << r.theorem1_rhs_3d << "  margin "
    << r.theorem1_margin_3d << "\n";
  o << "Region of attraction (40): radius " << r.roa_radius << " (3D form " << r.roa_radius_3d
    << "); start error ||lambda~(0)|| = " << r.start_error_norm << " -> start "
    << (r.start_inside_roa ? "inside" : "outside") << "\n\n";
  o << "Minimum time, start to setpoint (thrust, drag, net buoyancy and the scenario's mean current)\n";
  o << "  external force at the start, inertial: " << vec(r.external_force) << "\n";
  o << "  (a) per axis, rest to rest, bang-bang, no turning (start attitude):\n";
  for (int i = 0; i < 6; ++i) {
    o << "    " << axes[i] << ": distance " << r.axis_distance(i) << (i < 3 ? " m" : " rad") << " -> "
      << r.min_time_axis_s(i) << " s\n";
  }
  o << "  min_time_bound_s (max of (a)) = " << r.min_time_bound_s << " s\n";
  o << "  (b) turning allowed: " << r.translation_distance_m << " m at up to " << r.max_translational_force_n
    << " N -> lower_bound_turning_s = " << r.lower_bound_turning_s << " s\n";
  o << "      no controller can settle faster than this.\n";
  o << "\nWork of the run (limits: " << kMaxRunMemoryBytes / (1 << 30) << " GiB, " << kMaxRunComputeS / 3600 << " h)\n";
  o << "  " << r.work.steps << " steps";
  if (r.work.optimizer) {
    o << "; a solve at max_iterations takes up to " << r.work.solve_worst_s * 1e3
      << " ms (modelled), so at most " << r.work.compute_worst_s << " s of solving";
  }
  o << "; about " << r.work.memory_bytes / (1 << 20) << " MiB held for the run\n";
  for (const auto& n : r.notes) o << "\nnote: " << n << "\n";
  if (r.problems.empty()) {
    o << "\nresult: usable\n";
  } else {
    o << "\nresult: NOT usable as configured\n";
    for (const auto& p : r.problems) o << "  - " << p << "\n";
  }
  return o.str();
}

std::string toJson(const ConfigCheck& r) {
  JsonWriter j;
  j.beginObject();
  j.field("config", r.file).field("scenario", r.scenario).field("thrusters", r.thrusters);
  j.field("allocation_from_geometry", r.allocation_from_geometry).field("u_max", r.u_max);
  j.field("rank_S", r.rank_s).field("rank_SST", r.rank_sst);
  j.key("singular_values").array(r.singular_values);
  j.field("condition_number", r.condition_number);
  j.key("max_axis_force").array(std::vector<double>(r.max_axis_force.begin(), r.max_axis_force.end()));
  j.key("S_pinv").beginArray();
  for (Eigen::Index i = 0; i < r.pinv.rows(); ++i) {
    j.beginArray();
    for (Eigen::Index k = 0; k < r.pinv.cols(); ++k) j.value(r.pinv(i, k));
    j.endArray();
  }
  j.endArray();
  j.field("J_plus", r.j_plus).field("tau_max", r.tau_max);
  j.field("p5_holds", r.rank_sst == 6);
  j.field("plant_restoring_forces", r.plant_restoring_forces);
  j.field("g_bar", r.g_bar).field("g_bar_physical", r.g_bar_physical);
  j.field("assumption2_holds", r.tau_max > r.g_bar);
  j.field("gain_mode", r.gain_mode);
  j.key("kp").array(std::vector<double>(r.gains.kp.begin(), r.gains.kp.end()));
  j.key("kd").array(std::vector<double>(r.gains.kd.begin(), r.gains.kd.end()));
  j.key("ki").array(std::vector<double>(r.gains.ki.begin(), r.gains.ki.end()));
  j.field("theorem1_lhs", r.theorem1_lhs).field("theorem1_rhs", r.theorem1_rhs);
  j.field("theorem1_margin", r.theorem1_margin);
  j.field("theorem1_lhs_3d", r.theorem1_lhs_3d).field("theorem1_rhs_3d", r.theorem1_rhs_3d);
  j.field("theorem1_margin_3d", r.theorem1_margin_3d);
  j.field("roa_radius", r.roa_radius).field("roa_radius_3d", r.roa_radius_3d);
  j.field("start_error_norm", r.start_error_norm).field("start_inside_roa", r.start_inside_roa);
  j.key("axis_distance").array(std::vector<double>(r.axis_distance.begin(), r.axis_distance.end()));
  j.key("min_time_axis_s").array(std::vector<double>(r.min_time_axis_s.begin(), r.min_time_axis_s.end()));
  j.field("min_time_bound_s", r.min_time_bound_s);
  j.key("external_force").array(std::vector<double>(r.external_force.begin(), r.external_force.end()));
  j.field("translation_distance_m", r.translation_distance_m);
  j.field("max_translational_force_n", r.max_translational_force_n);
  j.field("lower_bound_turning_s", r.lower_bound_turning_s);
  j.key("work").beginObject().field("steps", r.work.steps).field("optimizer", r.work.optimizer);
  j.field("solve_worst_s", r.work.solve_worst_s).field("compute_worst_s", r.work.compute_worst_s);
  j.field("memory_bytes", r.work.memory_bytes).field("max_memory_bytes", kMaxRunMemoryBytes);
  j.field("max_compute_s", kMaxRunComputeS).endObject();
  j.field("usable", r.problems.empty());
  j.key("problems").array(r.problems);
  j.key("notes").array(r.notes);
  j.key("navigation").raw(r.navigation_json);
  j.endObject();
  return j.str();
}

}  // namespace holdfast::config
