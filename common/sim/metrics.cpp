#include "common/sim/metrics.h"

#include <algorithm>
#include <cmath>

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
    if (s.optimizer) {
      if (s.status != control::StepStatus::kOk) ++m.fallback_count;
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

}  // namespace holdfast::sim
