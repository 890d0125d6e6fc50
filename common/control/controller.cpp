#include "common/control/controller.h"

#include <algorithm>
#include <cmath>

#include "common/model/allocation.h"

namespace holdfast::control {

namespace {

SecondaryLawOptions lawFor(ControllerKind kind, SecondaryLawOptions law) {
  // LMPC's secondary law is PD (Shi et al. 2023); PD is PID without the integral.
  law.integral = !(kind == ControllerKind::kPd || kind == ControllerKind::kLmpc);
  return law;
}

MpcOptions mpcFor(ControllerKind kind, MpcOptions mpc) {
  mpc.contraction = kind == ControllerKind::kLmpc || kind == ControllerKind::kLbmpc;
  return mpc;
}

}  // namespace

double SolveTimeModel::at(int iterations, int horizon, int thrusters) const {
  const double size = static_cast<double>(horizon) * static_cast<double>(thrusters) / 30.0;
  return static_cast<double>(iterations) * iteration_s * std::pow(size, size_exponent);
}

Controller::Controller(ControllerOptions options)
    : options_(std::move(options)),
      law_(options_.model, lawFor(options_.kind, options_.law)),
      observer_(options_.model, options_.s, options_.observer_bandwidth_rad_s, options_.sample_period_s) {
  options_.law = law_.options();
  options_.mpc = mpcFor(options_.kind, options_.mpc);
  // Lockstep: the solver stops on iterations only, never on Ceres' clock.
  if (options_.deadline_clock == DeadlineClock::kModelled) options_.mpc.max_solver_time_s = 0.0;
  setHealth(std::vector<bool>(static_cast<size_t>(options_.s.cols()), true));
  thrust_est_ = ThrustVec::Zero(options_.s.cols());
  if (options_.mpc.thruster_time_constant_s > 0.0) {
    lag_ = ThrusterLag::over(options_.sample_period_s, options_.mpc.thruster_time_constant_s);
  }
  const size_t plan_size = static_cast<size_t>(options_.mpc.horizon * options_.s.cols());
  warm_.assign(plan_size, 0.0);
  job_.warm.assign(plan_size, 0.0);
  result_.plan.assign(plan_size, 0.0);
  result_plan_.assign(plan_size, 0.0);
  if (usesOptimizer(options_.kind)) {
    warm_used_.assign(plan_size, 0.0);
    mpc_ = std::make_unique<Mpc>(options_.model, static_cast<int>(options_.s.cols()), options_.mpc);
    // With a wall-clock deadline the solve runs on a worker the watchdog can give up on.
    if (options_.deadline_s > 0.0 && options_.deadline_clock == DeadlineClock::kWall) worker_ = std::thread([this] { workerLoop(); });
  }
}

Controller::~Controller() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    abort_ = true;
  }
  job_cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void Controller::setHealth(const std::vector<bool>& healthy) {
  const Eigen::Index n = options_.s.cols();
  std::vector<bool> mask(static_cast<size_t>(n), true);
  for (size_t i = 0; i < healthy.size() && i < mask.size(); ++i) mask[i] = healthy[i];
  if (mask == healthy_ && s_health_.cols() == n) return;
  healthy_ = mask;
  s_health_ = model::withHealth(options_.s, healthy_);
  // A failure can leave a degree of freedom no thruster acts on: stop asking for it.
  axis_share_ = model::controllableShare(s_health_, 1e-9);
  law_.setAxisShare(axis_share_);
  lower_ = options_.lower_n.size() == n ? options_.lower_n : ThrustVec::Constant(n, -options_.u_max);
  upper_ = options_.upper_n.size() == n ? options_.upper_n : ThrustVec::Constant(n, options_.u_max);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!healthy_[static_cast<size_t>(i)]) lower_(i) = upper_(i) = 0.0;
  }
}

void Controller::setSolveHook(std::function<void(long long)> hook) {
  std::lock_guard<std::mutex> lock(mutex_);
  hook_ = std::move(hook);
}

void Controller::reset() {
  law_.reset();
  observer_.reset();
  have_prev_ = false;
  have_warm_ = false;
  thrust_est_.setZero(options_.s.cols());
}

Controller::Snapshot Controller::snapshot() const {
  Snapshot s;
  s.integral = law_.integral();
  s.disturbance_estimate = observer_.estimateInertial();
  s.have_prev = have_prev_;
  s.x_prev = x_prev_;
  if (have_warm_) s.warm = warm_;
  s.thrust_est = thrust_est_;
  return s;
}

bool Controller::restore(const Snapshot& s) {
  if (!s.warm.empty() && s.warm.size() != warm_.size()) return false;
  law_.setIntegral(s.integral);
  observer_.setEstimate(s.disturbance_estimate);
  have_prev_ = s.have_prev;
  x_prev_ = s.x_prev;
  have_warm_ = !s.warm.empty() && usesOptimizer(options_.kind);
  if (have_warm_) std::copy(s.warm.begin(), s.warm.end(), warm_.begin());
  thrust_est_ = s.thrust_est.size() == options_.s.cols() ? s.thrust_est : ThrustVec::Zero(options_.s.cols());
  return true;
}

void Controller::shiftInto(const std::vector<double>& plan) {
  const size_t n = static_cast<size_t>(options_.s.cols());
  if (plan.size() < n) return;
  for (size_t i = 0; i + n < plan.size(); ++i) warm_[i] = plan[i + n];
  for (size_t i = plan.size() - n; i < plan.size(); ++i) warm_[i] = plan[i];  // last stage repeated
}

double Controller::contractionMargin(const model::AllocMatrix& s, const State& x, const ThrustVec& u0,
                                     const ThrustVec& u_omega) {
  return x.tail<6>().dot(s * (u_omega - u0));
}

bool Controller::contractionHolds(const MpcOptions& mpc, const model::AllocMatrix& s, const State& x,
                                  const ThrustVec& u0, const ThrustVec& u_omega) {
  const auto nu = x.tail<6>();
  const double scale = (s.transpose() * nu).cwiseAbs().sum() * std::max(u0.cwiseAbs().maxCoeff(), 1.0);
  const double rounding = 1e-12 * (1.0 + scale);
  if (mpc.contraction_form == ContractionForm::kPerAxis) {
    // Each axis: nu_i (S (u_omega - u0))_i >= -tol / 6 (E17); implies the sum.
    const Vec6 per_axis = nu.cwiseProduct(s * (u_omega - u0));
    return per_axis.minCoeff() >= -mpc.contraction_tolerance_w / 6.0 - rounding;
  }
  return contractionMargin(s, x, u0, u_omega) >= -mpc.contraction_tolerance_w - rounding;
}

ThrustVec Controller::secondaryThrust(const Vec6& wrench, bool* saturated) const {
  const model::BoundedAllocation a = model::allocateBounded(s_health_, wrench, lower_, upper_);
  *saturated = a.saturated;
  return a.u;
}

ControlOutput Controller::fallback(ControlOutput out, StepStatus status, const char* detail) {
  out.mode = CommandMode::kThrust;
  out.thrust = out.u_secondary;
  out.law = ActiveLaw::kSecondary;
  out.status = status;
  out.detail = detail;
  return out;
}

ControlOutput Controller::step(const ControlInput& in, Clock::time_point received) {
  ControlOutput out;
  out.step = in.step;
  const Eigen::Index n = options_.s.cols();
  out.thrust = ThrustVec::Zero(n);
  out.u_secondary = ThrustVec::Zero(n);
  if (!in.thrust_allowed) {
    out.law = ActiveLaw::kHold;
    out.status = StepStatus::kNeutral;
    out.detail = "vehicle mode: neutral output";
    if (!neutral_) reset();
    neutral_ = true;
    return out;
  }
  neutral_ = false;
  if (!in.state_valid) {
    out.law = ActiveLaw::kHold;
    out.status = StepStatus::kNoNavigation;
    out.detail = "no navigation estimate: zero thrust";
    have_prev_ = false;  // the observer starts again from the first estimate
    if (have_warm_) {
      std::copy(warm_.begin(), warm_.end(), warm_used_.begin());
      shiftInto(warm_);
    }
    return out;
  }
  if (!in.x.allFinite() || !in.eta_d.allFinite() || !in.tau_e_inertial.allFinite()) {
    out.law = ActiveLaw::kHold;
    out.status = StepStatus::kNonFiniteState;
    out.detail = "non-finite state, setpoint or disturbance: zero thrust";
    if (have_warm_) {
      std::copy(warm_.begin(), warm_.end(), warm_used_.begin());
      shiftInto(warm_);
    }
    return out;
  }

  // The lagged thrust now: last period's applied command through the
  // thrusters' first-order response (used by the MPC when it models it).
  if (options_.mpc.thruster_time_constant_s > 0.0 && in.has_applied && in.u_applied.size() == n) {
    thrust_est_ = lag_.next(thrust_est_, in.u_applied);
  }
  // Disturbance feedforward (paper-notes "Feedforward").
  if (options_.feedforward == Feedforward::kObserver && have_prev_ && in.has_applied && in.u_applied.size() == n) {
    observer_.update(x_prev_, in.u_applied, in.x);
  }
  const Vec6 eta = in.x.head<6>();
  Vec6 tau_e_body = Vec6::Zero();
  if (options_.feedforward == Feedforward::kTruth) {
    tau_e_body = model::inertialToBody<double>(eta, in.tau_e_inertial);
    out.disturbance_estimate = in.tau_e_inertial;
  } else if (options_.feedforward == Feedforward::kObserver) {
    tau_e_body = observer_.estimateBody(eta);
    out.disturbance_estimate = observer_.estimateInertial();
  }

  out.wrench = law_.wrench(in.x, in.eta_d, tau_e_body);
  bool saturated = false;
  out.u_secondary = secondaryThrust(out.wrench, &saturated);
  out.lyapunov = law_.lyapunov(in.x, in.eta_d);
  out.integral = law_.integral();

  if (!usesOptimizer(options_.kind)) {
    out.mode = CommandMode::kWrench;  // the allocator maps it with a bounded allocation
    out.thrust = out.u_secondary;
    out.law = ActiveLaw::kSecondary;
  } else {
    if (!have_warm_) {
      // The first solve starts from the secondary law held over the horizon.
      for (size_t i = 0; i < warm_.size(); ++i) warm_[i] = out.u_secondary(static_cast<Eigen::Index>(i % static_cast<size_t>(n)));
      have_warm_ = true;
    }
    std::copy(warm_.begin(), warm_.end(), warm_used_.begin());
    bool finished = false;
    if (in.force_fallback) {
      out = fallback(out, StepStatus::kDeadlineMissed, "replayed deadline miss: secondary law");
    } else {
      const bool has_deadline = options_.deadline_s > 0.0;
      const bool modelled = options_.deadline_clock == DeadlineClock::kModelled;
      const auto deadline = received + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(options_.deadline_s));
      MpcInput input;
      input.x0 = in.x;
      input.eta_d = in.eta_d;
      input.eta_ref = in.eta_preview;
      input.tau_e_body = tau_e_body;
      if (options_.mpc_integral_disturbance) input.tau_e_body += law_.integralForce(eta);
      input.u_omega = out.u_secondary;
      input.lower = lower_;
      input.upper = upper_;
      input.s = s_health_;
      input.axis_share = axis_share_;
      input.thrust_now = thrust_est_;
      if (!has_deadline || modelled) {
        // No deadline, or a modelled one (lockstep): solve here to the iteration limit.
        std::function<void(long long)> hook;
        {
          std::lock_guard<std::mutex> lock(mutex_);
          hook = hook_;
        }
        if (hook) hook(in.step);
        mpc_->setPlan(warm_);
        const auto started = Clock::now();
        out.solve = mpc_->solve(input, nullptr);
        out.solve.solve_time_s = std::chrono::duration<double>(Clock::now() - started).count();
        std::copy(mpc_->plan().begin(), mpc_->plan().end(), result_plan_.begin());
        finished = true;
        if (has_deadline) {
          out.modelled_solve_s = options_.solve_time_model.at(out.solve.iterations, options_.mpc.horizon, static_cast<int>(n));
          // Late on the modelled clock: discarded, as a late result in real time is.
          finished = out.modelled_solve_s <= options_.deadline_s;
        }
      } else {
        std::unique_lock<std::mutex> lock(mutex_);
        job_.id = in.step;
        job_.input = input;
        std::copy(warm_.begin(), warm_.end(), job_.warm.begin());
        job_pending_ = true;  // replaces a job the worker has not started
        result_ready_ = false;
        job_cv_.notify_one();
        const auto ready = [&] { return result_ready_ && result_.id == in.step; };
        done_cv_.wait_until(lock, deadline, ready);
        if (ready() && result_.finished <= deadline) {
          finished = true;
          out.solve = result_.summary;
          std::copy(result_.plan.begin(), result_.plan.end(), result_plan_.begin());
          result_ready_ = false;
        } else {
          // Late: never apply it. Drop the job if it has not started, else abort it.
          if (job_pending_ && job_.id == in.step) job_pending_ = false;
          if (running_id_ == in.step) abort_ = true;
          result_ready_ = false;
        }
      }
      if (!finished) {
        out = fallback(out, StepStatus::kDeadlineMissed,
                       modelled ? "modelled solve time over the deadline: secondary law"
                                : "solver missed the deadline: secondary law");
      } else if (!out.solve.usable) {
        out = fallback(out, StepStatus::kSolverFailed, "solver returned no usable solution: secondary law");
      } else {
        ThrustVec u0(n);
        for (Eigen::Index i = 0; i < n; ++i) u0(i) = result_plan_[static_cast<size_t>(i)];
        const double tol = options_.projection_tolerance * options_.u_max;
        bool bounds_ok = u0.allFinite();
        for (Eigen::Index i = 0; i < n; ++i) {
          if (u0(i) > upper_(i) && u0(i) - upper_(i) <= tol) u0(i) = upper_(i);
          if (u0(i) < lower_(i) && lower_(i) - u0(i) <= tol) u0(i) = lower_(i);
          if (u0(i) > upper_(i) || u0(i) < lower_(i)) bounds_ok = false;
        }
        bool contraction_ok = true;
        if (options_.mpc.contraction) {
          // (18) as written (paper E9): Wdot(omega) - Wdot(u0) on the model...
          out.contraction_margin = law_.lyapunovRate(in.x, in.eta_d, s_health_ * out.u_secondary + tau_e_body) -
                                   law_.lyapunovRate(in.x, in.eta_d, s_health_ * u0 + tau_e_body);
          // ...checked in its exact reduced form (E12), in the configured form (E17).
          contraction_ok = contractionHolds(options_.mpc, s_health_, in.x, u0, out.u_secondary);
        }
        if (!bounds_ok) {
          out = fallback(out, StepStatus::kBoundViolated, "first move outside the thrust box: secondary law");
        } else if (!contraction_ok) {
          out = fallback(out, StepStatus::kContractionViolated, "first move violates (18): secondary law");
        } else {
          out.mode = CommandMode::kThrust;
          out.thrust = u0;
          out.law = ActiveLaw::kOptimizer;
          out.status = StepStatus::kOk;
          out.solved = true;
        }
      }
    }
    // Next warm start: the finished solve's plan, else the last warm start, shifted.
    if (finished && out.solve.usable) {
      shiftInto(result_plan_);
    } else {
      shiftInto(warm_);
    }
  }

  law_.integrate(in.x, in.eta_d, options_.sample_period_s, saturated);  // paper E5
  x_prev_ = in.x;
  have_prev_ = true;
  return out;
}

void Controller::workerLoop() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    job_cv_.wait(lock, [&] { return stop_ || job_pending_; });
    if (stop_) return;
    job_pending_ = false;
    const long long id = job_.id;
    running_id_ = id;
    abort_ = false;
    const std::function<void(long long)> hook = hook_;
    MpcInput input = job_.input;
    mpc_->setPlan(job_.warm);
    lock.unlock();

    if (hook) hook(id);
    const auto started = Clock::now();
    MpcSummary summary = mpc_->solve(input, &abort_);
    // The watchdog's own measure, the same for both solver back ends.
    summary.solve_time_s = std::chrono::duration<double>(Clock::now() - started).count();
    const auto finished = Clock::now();

    lock.lock();
    running_id_ = -1;
    if (!abort_.load()) {  // a late result is discarded
      result_.id = id;
      result_.summary = summary;
      std::copy(mpc_->plan().begin(), mpc_->plan().end(), result_.plan.begin());
      result_.finished = finished;
      result_ready_ = true;
      done_cv_.notify_all();
    }
  }
}

}  // namespace holdfast::control
