#include "common/sim/report.h"

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <sstream>

#include "common/util/format.h"
#include "common/util/json.h"

namespace holdfast::sim {

void writeCsv(std::ostream& out, const std::vector<StepRecord>& steps, const std::vector<std::string>& names) {
  const char* eta[6] = {"x", "y", "z", "phi", "theta", "psi"};
  const char* nu[6] = {"u", "v", "w", "p", "q", "r"};
  out << "step,t";
  for (auto* e : eta) out << "," << e;
  for (auto* v : nu) out << "," << v;
  for (auto* e : eta) out << "," << e << "_d";
  for (int i = 0; i < 6; ++i) out << ",tau_e" << i;
  for (const auto& n : names) out << ",cmd_" << n;
  for (const auto& n : names) out << ",applied_" << n;
  for (const auto& n : names) out << ",healthy_" << n;
  out << ",mode,law,status,solve_ms,step_ms,iterations,cost,contraction_margin";
  for (int i = 0; i < 6; ++i) out << ",dist_est" << i;
  for (auto* e : eta) out << ",est_" << e;
  for (auto* v : nu) out << ",est_" << v;
  out << ",nav_health,nav_sigma_h";
  for (const auto& n : names) out << ",esc_" << n;
  out << ",vehicle_mode";
  out << "\n";
  const auto num = [&](double v) { out << "," << formatDouble(v); };
  for (const auto& s : steps) {
    out << s.step << "," << formatDouble(s.t);
    for (int i = 0; i < 12; ++i) num(s.x(i));
    for (int i = 0; i < 6; ++i) num(s.eta_d(i));
    for (int i = 0; i < 6; ++i) num(s.tau_e(i));
    for (Eigen::Index i = 0; i < s.u_cmd.size(); ++i) num(s.u_cmd(i));
    for (Eigen::Index i = 0; i < s.u_applied.size(); ++i) num(s.u_applied(i));
    for (size_t i = 0; i < names.size(); ++i) out << "," << (i < s.healthy.size() && !s.healthy[i] ? 0 : 1);
    out << "," << (s.mode == control::CommandMode::kThrust ? "THRUST" : "WRENCH") << "," << control::toString(s.law)
        << "," << control::toString(s.status);
    num(s.solve_ms);
    num(s.step_ms);
    out << "," << s.iterations;
    num(s.cost);
    out << "," << (std::isfinite(s.contraction_margin) ? formatDouble(s.contraction_margin) : "");
    for (int i = 0; i < 6; ++i) num(s.disturbance_estimate(i));
    for (int i = 0; i < 12; ++i) num(s.est(i));
    out << "," << s.nav_health;
    num(std::sqrt(std::max(0.0, s.nav_cov(0, 0) + s.nav_cov(1, 1))));
    for (size_t i = 0; i < names.size(); ++i) {
      if (static_cast<Eigen::Index>(i) < s.esc_us.size()) {
        num(s.esc_us(static_cast<Eigen::Index>(i)));
      } else {
        out << ",";
      }
    }
    out << "," << ops::modeLabel(static_cast<ops::VehicleMode>(s.vehicle_mode), static_cast<ops::FailsafeAction>(s.failsafe_action));
    out << "\n";
  }
}

namespace {

void optional(JsonWriter& j, const char* k, const std::optional<double>& v) {
  j.key(k);
  if (v && std::isfinite(*v)) {
    j.value(*v);
  } else {
    j.null();
  }
}

}  // namespace

std::string summaryJson(const RunInfo& info, const Metrics& m, const std::string& extra) {
  JsonWriter j;
  j.beginObject();
  j.field("run_id", info.run_id).field("mode", info.mode).field("config", info.config_file);
  j.field("profile", info.profile).field("scenario", info.scenario).field("controller", info.controller);
  j.field("feedforward", info.feedforward).field("horizon", info.horizon).field("u_max", info.u_max);
  j.field("u_min", info.u_min);
  j.field("sensors", info.sensors).field("thrusters", info.thrusters);
  if (!info.solver.empty()) j.field("solver", info.solver);
  j.key("injections").beginArray();
  for (const auto& in : info.injections) j.value(in);
  j.endArray();
  optional(j, "settle_time_s", m.settle_time_s);
  j.field("settled", m.settle_time_s.has_value());
  j.field("final_pos_err_m", m.final_pos_err_m).field("final_att_err_rad", m.final_att_err_rad);
  j.field("iae_pos", m.iae_pos).field("iae_att", m.iae_att).field("iae", m.iae);
  j.field("thrust_impulse_ns", m.thrust_impulse_ns).field("max_abs_u", m.max_abs_u);
  optional(j, "solve_ms_p50", m.solve_ms_p50);
  optional(j, "solve_ms_p99", m.solve_ms_p99);
  j.field("step_ms_p50", m.step_ms_p50).field("step_ms_p99", m.step_ms_p99);
  j.field("fallback_count", m.fallback_count).field("deadline_misses", m.deadline_misses);
  j.field("solver_time_limit_hits", m.solver_time_limit_hits);
  j.field("dropped_messages", m.dropped_messages);
  j.field("no_navigation_steps", m.no_navigation_steps);
  // Navigation (truth minus estimate) and station keeping (truth minus
  // setpoint) over the hold window, issue #11.
  optional(j, "nav_err_h_rms_m", m.nav_err_h_rms_m);
  optional(j, "nav_err_h_p95_m", m.nav_err_h_p95_m);
  optional(j, "nav_err_depth_p95_m", m.nav_err_depth_p95_m);
  optional(j, "nav_err_heading_p95_rad", m.nav_err_heading_p95_rad);
  optional(j, "nav_nees_mean", m.nav_nees_mean);
  j.field("nav_nees_dim", m.nav_nees_dim);
  optional(j, "nav_within_3sigma_frac", m.nav_within_3sigma_frac);
  j.field("nav_outliers_rejected", m.nav_outliers_rejected);
  optional(j, "hold_err_h_rms_m", m.hold_err_h_rms_m);
  optional(j, "hold_err_h_p95_m", m.hold_err_h_p95_m);
  optional(j, "hold_err_depth_p95_m", m.hold_err_depth_p95_m);
  optional(j, "hold_err_heading_p95_rad", m.hold_err_heading_p95_rad);
  optional(j, "thrust_tv_per_s", m.thrust_tv_per_s);
  optional(j, "inject_max_err_h_m", m.inject_max_err_h_m);
  optional(j, "inject_recovery_s", m.inject_recovery_s);
  j.field("wall_s", m.wall_s).field("realtime_factor", m.realtime_factor);
  j.field("sim_s", m.sim_s).field("steps", m.steps);
  j.key("paper_lbmpc_settle_s");
  if (info.paper_lbmpc_settle_s > 0) {
    j.value(info.paper_lbmpc_settle_s);
  } else {
    j.null();
  }
  j.field("vehicle_mode_final", m.vehicle_mode_final);
  j.key("events").beginArray();
  for (const auto& e : m.events) {
    j.beginObject();
    j.field("t_s", e.t_s).field("kind", e.kind).field("detail", e.detail);
    j.endObject();
  }
  j.endArray();
  j.field("output_dir", info.output_dir);
  j.endObject();
  std::string s = j.str();
  if (!extra.empty()) s.insert(s.size() - 1, "," + extra);
  return s;
}

std::string summaryText(const RunInfo& info, const Metrics& m) {
  std::ostringstream o;
  char buf[256];
  const auto opt = [](const std::optional<double>& v, const char* unit) {
    if (!v || !std::isfinite(*v)) return std::string("n/a");
    char b[64];
    std::snprintf(b, sizeof b, "%.3f%s", *v, unit);
    return std::string(b);
  };
  o << "run " << info.run_id << " (" << info.mode << "): " << info.controller << " on " << info.profile
    << ", scenario " << info.scenario << ", feedforward " << info.feedforward << "\n";
  o << "  sensors " << info.sensors << ", thrusters " << info.thrusters;
  if (!info.solver.empty()) o << ", solver " << info.solver;
  for (const auto& in : info.injections) o << ", inject " << in;
  o << "\n";
  o << "  settle_time_s       " << (m.settle_time_s ? opt(m.settle_time_s, " s") : std::string("never (did not settle)"));
  if (info.paper_lbmpc_settle_s > 0) o << "   (paper's LBMPC: " << info.paper_lbmpc_settle_s << " s)";
  o << "\n";
  std::snprintf(buf, sizeof buf, "  final error         %.4f m, %.4f rad\n", m.final_pos_err_m, m.final_att_err_rad);
  o << buf;
  std::snprintf(buf, sizeof buf, "  iae                 %.3f (position %.3f m s, attitude %.3f rad s)\n", m.iae, m.iae_pos, m.iae_att);
  o << buf;
  std::snprintf(buf, sizeof buf, "  thrust impulse      %.1f N s, max |u| commanded %.3f N (limit %.1f N)\n",
                m.thrust_impulse_ns, m.max_abs_u, info.u_max);
  o << buf;
  o << "  solve p50 / p99     " << opt(m.solve_ms_p50, " ms") << " / " << opt(m.solve_ms_p99, " ms") << "\n";
  std::snprintf(buf, sizeof buf, "  step p50 / p99      %.3f ms / %.3f ms\n", m.step_ms_p50, m.step_ms_p99);
  o << buf;
  o << "  fallbacks           " << m.fallback_count << " (deadline misses " << m.deadline_misses << ")\n";
  if (m.hold_err_h_p95_m) {
    std::snprintf(buf, sizeof buf, "  hold (t >= 20 s)    horizontal p95 %.3f m (rms %.3f), depth p95 %.3f m, heading p95 %.4f rad; thrust variation %s N/s\n",
                  *m.hold_err_h_p95_m, m.hold_err_h_rms_m.value_or(NAN), m.hold_err_depth_p95_m.value_or(NAN),
                  m.hold_err_heading_p95_rad.value_or(NAN), opt(m.thrust_tv_per_s, "").c_str());
    o << buf;
  }
  if (m.realistic_sensors) {
    std::snprintf(buf, sizeof buf, "  navigation          error horizontal p95 %s, depth p95 %s, heading p95 %s; NEES %s (dim %d), within 3 sigma %s; %lld rejected\n",
                  opt(m.nav_err_h_p95_m, " m").c_str(), opt(m.nav_err_depth_p95_m, " m").c_str(),
                  opt(m.nav_err_heading_p95_rad, " rad").c_str(), opt(m.nav_nees_mean, "").c_str(), m.nav_nees_dim,
                  opt(m.nav_within_3sigma_frac, "").c_str(), m.nav_outliers_rejected);
    o << buf;
    if (m.no_navigation_steps > 0) o << "  no estimate yet     " << m.no_navigation_steps << " steps at zero thrust\n";
  }
  if (m.inject_max_err_h_m) {
    o << "  injected fault      max horizontal error " << opt(m.inject_max_err_h_m, " m") << ", recovered under 0.5 m "
      << (m.inject_recovery_s ? opt(m.inject_recovery_s, " s after its end") : std::string("never")) << "\n";
  }
  o << "  vehicle mode        " << (m.vehicle_mode_final.empty() ? "n/a" : m.vehicle_mode_final) << " at the end";
  int shown = 0;
  for (const auto& e : m.events) {
    if (shown++ == 0) o << "; events:";
    if (shown > 8) {
      o << " ...";
      break;
    }
    std::snprintf(buf, sizeof buf, "\n    %7.2f s  %-8s %s", e.t_s, e.kind.c_str(), e.detail.c_str());
    o << buf;
  }
  o << "\n";
  std::snprintf(buf, sizeof buf, "  simulated %.1f s in %.2f s wall: %.1fx real time\n", m.sim_s, m.wall_s, m.realtime_factor);
  o << buf;
  return o.str();
}

}  // namespace holdfast::sim
