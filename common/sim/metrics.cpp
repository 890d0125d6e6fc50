#include "common/sim/metrics.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

namespace holdfast::sim {

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  // Nearest rank.
  const double rank = std::ceil(p / 100.0 * static_cast<double>(v.size()));
  const size_t idx = static_cast<size_t>(std::clamp(rank, 1.0, static_cast<double>(v.size()))) - 1;
  return v[idx];
}

Metrics computeMetrics(const std::vector<StepRecord>& steps, const State& final_state, double dt,
                       const Tolerances& tol, double wall_s) {
  Metrics m;
  m.steps = static_cast<long long>(steps.size());
  m.sim_s = static_cast<double>(steps.size()) * dt;
  m.wall_s = wall_s;
  m.realtime_factor = wall_s > 0.0 ? m.sim_s / wall_s : 0.0;
  std::vector<double> solve, step_ms;
  // Errors at every sample instant, and at the end of the run.
  std::vector<std::pair<double, bool>> inside;  // (t, within tolerance)
  const auto errors = [](const State& x, const Vec6& eta_d, double* pos, double* att) {
    const Vec6 e = model::poseError(x.head<6>(), eta_d);
    *pos = e.head<3>().norm();
    *att = e.tail<3>().norm();
    return e;
  };
  for (const auto& s : steps) {
    double pos = 0, att = 0;
    const Vec6 e = errors(s.x, s.eta_d, &pos, &att);
    m.iae_pos += pos * dt;
    m.iae_att += att * dt;
    inside.emplace_back(s.t, pos < tol.position_m && e.tail<3>().cwiseAbs().maxCoeff() < tol.angle_rad);
    for (Eigen::Index i = 0; i < s.u_applied.size(); ++i) m.thrust_impulse_ns += std::abs(s.u_applied(i)) * dt;
    if (s.u_cmd.size() > 0) m.max_abs_u = std::max(m.max_abs_u, s.u_cmd.cwiseAbs().maxCoeff());
    if (!s.nav_valid || s.status == control::StepStatus::kNoNavigation) ++m.no_navigation_steps;
    if (s.optimizer) {
      if (s.status != control::StepStatus::kOk && s.status != control::StepStatus::kNoNavigation &&
          s.status != control::StepStatus::kNeutral) {
        ++m.fallback_count;
      }
      if (s.status == control::StepStatus::kDeadlineMissed) ++m.deadline_misses;
      if (s.solved || s.status == control::StepStatus::kBoundViolated ||
          s.status == control::StepStatus::kContractionViolated || s.status == control::StepStatus::kSolverFailed) {
        solve.push_back(s.solve_ms);
      }
      if (s.time_limit_hit) ++m.solver_time_limit_hits;
    }
    step_ms.push_back(s.step_ms);
  }
  m.iae = m.iae_pos + m.iae_att;
  if (!steps.empty()) {
    double pos = 0, att = 0;
    const Vec6 e = errors(final_state, steps.back().eta_d, &pos, &att);
    m.final_pos_err_m = pos;
    m.final_att_err_rad = att;
    const bool end_inside = pos < tol.position_m && e.tail<3>().cwiseAbs().maxCoeff() < tol.angle_rad;
    inside.emplace_back(m.sim_s, end_inside);
    // Settled at t: inside from t until the end of the run.
    if (end_inside) {
      size_t first = inside.size() - 1;
      while (first > 0 && inside[first - 1].second) --first;
      m.settle_time_s = inside[first].first;
    }
  }
  if (!solve.empty()) {
    m.solve_ms_p50 = percentile(solve, 50);
    m.solve_ms_p99 = percentile(solve, 99);
  }
  m.step_ms_p50 = percentile(step_ms, 50);
  m.step_ms_p99 = percentile(step_ms, 99);
  return m;
}

void addNavigationMetrics(Metrics* m, const std::vector<StepRecord>& steps, double dt, const HoldWindow& w) {
  m->realistic_sensors = w.realistic_sensors;
  std::vector<double> nav_h, nav_d, nav_psi, hold_h, hold_d, hold_psi, nees;
  double nav_h2 = 0, hold_h2 = 0, tv = 0, tv_s = 0;
  long long within[4] = {0, 0, 0, 0}, n_cov = 0;
  const StepRecord* prev = nullptr;
  for (const auto& s : steps) {
    m->nav_outliers_rejected = std::max(m->nav_outliers_rejected, s.nav_rejected);
    if (s.t < w.hold_start_s - 1e-9) {
      prev = &s;
      continue;
    }
    const Vec6 he = model::poseError(s.x.head<6>(), s.eta_d);
    hold_h.push_back(he.head<2>().norm());
    hold_h2 += he.head<2>().squaredNorm();
    hold_d.push_back(std::abs(he(2)));
    hold_psi.push_back(std::abs(he(5)));
    if (prev != nullptr && prev->u_applied.size() == s.u_applied.size()) {
      tv += (s.u_applied - prev->u_applied).cwiseAbs().sum();
      tv_s += dt;
    }
    prev = &s;
    if (!s.nav_valid) continue;
    const Vec6 ne = model::poseError(s.x.head<6>(), s.est.head<6>());
    nav_h.push_back(ne.head<2>().norm());
    nav_h2 += ne.head<2>().squaredNorm();
    nav_d.push_back(std::abs(ne(2)));
    nav_psi.push_back(std::abs(ne(5)));
    if (w.realistic_sensors) {
      const Eigen::Vector4d e(ne(0), ne(1), ne(2), ne(5));
      const Eigen::LDLT<Eigen::Matrix4d> ldlt(s.nav_cov);
      if (ldlt.info() == Eigen::Success && s.nav_cov.diagonal().minCoeff() > 0) {
        nees.push_back(e.dot(ldlt.solve(e)));
        for (int i = 0; i < 4; ++i) within[i] += std::abs(e(i)) <= 3.0 * std::sqrt(s.nav_cov(i, i)) ? 1 : 0;
        ++n_cov;
      }
    }
  }
  if (!hold_h.empty()) {
    m->hold_err_h_rms_m = std::sqrt(hold_h2 / static_cast<double>(hold_h.size()));
    m->hold_err_h_p95_m = percentile(hold_h, 95);
    m->hold_err_depth_p95_m = percentile(hold_d, 95);
    m->hold_err_heading_p95_rad = percentile(hold_psi, 95);
  }
  if (tv_s > 0) m->thrust_tv_per_s = tv / tv_s;
  if (!nav_h.empty()) {
    m->nav_err_h_rms_m = std::sqrt(nav_h2 / static_cast<double>(nav_h.size()));
    m->nav_err_h_p95_m = percentile(nav_h, 95);
    m->nav_err_depth_p95_m = percentile(nav_d, 95);
    m->nav_err_heading_p95_rad = percentile(nav_psi, 95);
  }
  if (n_cov > 0) {
    double sum = 0;
    for (double v : nees) sum += v;
    m->nav_nees_mean = sum / static_cast<double>(n_cov);
    m->nav_within_3sigma_frac = static_cast<double>(*std::min_element(within, within + 4)) / static_cast<double>(n_cov);
  }
  if (w.have_fault) {
    double worst = 0;
    bool any = false;
    std::optional<double> back;
    for (const auto& s : steps) {
      const double e = model::poseError(s.x.head<6>(), s.eta_d).head<2>().norm();
      if (s.t >= w.fault_start_s - 1e-9 && s.t <= w.fault_end_s + 10.0 + 1e-9) {
        worst = std::max(worst, e);
        any = true;
      }
      if (!back && std::isfinite(w.fault_end_s) && s.t >= w.fault_end_s - 1e-9 && e < 0.5) back = s.t - w.fault_end_s;
    }
    if (any) m->inject_max_err_h_m = worst;
    m->inject_recovery_s = back;
  }
}

}  // namespace holdfast::sim
