// The controller every Holdfast process runs (service, sim, compare,
// replay): PD, PID, MPC, LMPC or LBMPC, with the deadline watchdog.
//
// The deadline has two clocks (docs/sil.md, "What is deterministic"):
//  * kWall (real time): the solve runs on a worker thread; step() waits for
//    it until the deadline (measured from the state's receipt, which the
//    caller passes in as a steady_clock time point) and otherwise applies the
//    secondary law for that period, discards the late result and reports
//    DEADLINE_MISSED.
//  * kModelled (lockstep: sim, sil, compare, replay): the solve runs on the
//    calling thread to its iteration limit, and the deadline is checked
//    against a modelled solve time (SolveTimeModel) instead of the clock, so
//    the same inputs give the same commands on a quiet or a loaded machine;
//    a modelled miss is handled exactly like a late result. After every solve the first move is checked: projected onto
// the thrust box if it overshoots by at most 1e-6 u_max, then the bounds and
// (18) are checked exactly; a failure applies the secondary law and says why.
//
// step() never throws and the fallback path does not allocate.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "common/control/mpc.h"
#include "common/control/observer.h"
#include "common/control/secondary_law.h"
#include "common/control/thruster_lag.h"
#include "common/control/types.h"

namespace holdfast::control {

using Clock = std::chrono::steady_clock;

enum class CommandMode { kThrust, kWrench };

enum class DeadlineClock { kWall, kModelled };

// The solve time the lockstep deadline is checked against: a fixed cost per
// solver iteration that grows with the size of the decision vector (dense
// QR of an (N n)-column Jacobian: about cubic),
//   t = iterations * iteration_s * (N n / 30)^size_exponent,
// calibrated on this machine (bench/results.md, "solve-time model").
struct SolveTimeModel {
  double iteration_s = 4.5e-5;   // one iteration at N n = 30 (N = 5, six thrusters)
  double size_exponent = 3.0;
  double at(int iterations, int horizon, int thrusters) const;
};

struct ControllerOptions {
  ControllerKind kind = ControllerKind::kLbmpc;
  model::VehicleParams model;        // the controller's model (no model error)
  model::AllocMatrix s;              // full allocation matrix
  double u_max = 8.0;
  // Per-thruster thrust limits (asymmetric for a T200-like thruster);
  // empty: -+u_max.
  ThrustVec lower_n, upper_n;
  double sample_period_s = 0.02;
  SecondaryLawOptions law;           // gains and anti-windup; `integral` is set from kind
  Feedforward feedforward = Feedforward::kObserver;
  double observer_bandwidth_rad_s = 2.0;
  MpcOptions mpc;                    // `contraction` is set from kind
  double deadline_s = 0.010;         // <= 0: wait for the solver however long it takes
  DeadlineClock deadline_clock = DeadlineClock::kWall;
  SolveTimeModel solve_time_model;   // kModelled only
  // Offset-free MPC: the prediction model also holds the secondary law's
  // integral force J^T Ki I as a constant disturbance, so that at rest the
  // optimiser and the secondary law agree on the thrust that holds station.
  bool mpc_integral_disturbance = true;
  double projection_tolerance = 1e-6;  // of u_max
};

struct ControlInput {
  long long step = 0;
  double time_s = 0.0;
  State x = State::Zero();
  Vec6 eta_d = Vec6::Zero();
  Vec6 tau_e_inertial = Vec6::Zero();   // what the disturbance generator says (feedforward truth)
  bool has_applied = false;             // u_applied: the thrust applied over the previous sample
  ThrustVec u_applied;
  // Replay of a recorded deadline miss: apply the secondary law without solving.
  bool force_fallback = false;
  // False while the navigation filter has no estimate: zero thrust, and the
  // integral and observer start again when it has one.
  bool state_valid = true;
  // The vehicle mode (ops::VehicleOps): false while DISARMED, in ESTOP or a
  // neutral failsafe: zero thrust, no solve, no integration; when it comes
  // back the integral, observer and warm start begin again (arming never
  // carries over what an earlier dive integrated).
  bool thrust_allowed = true;
  // Guidance: the reference over the MPC's horizon (MpcInput::eta_ref);
  // empty: eta_d held. The secondary law uses eta_d (the reference now).
  std::vector<Vec6> eta_preview;
};

struct ControlOutput {
  long long step = 0;
  CommandMode mode = CommandMode::kThrust;
  ThrustVec thrust;                     // thrust mode: the command; wrench mode: its bounded allocation
  Vec6 wrench = Vec6::Zero();           // the secondary law's wrench (wrench mode: the command)
  ActiveLaw law = ActiveLaw::kSecondary;
  StepStatus status = StepStatus::kOk;
  const char* detail = "";              // why, when status != OK
  bool solved = false;                  // a solve finished in time and was checked
  MpcSummary solve;
  double modelled_solve_s = 0.0;        // kModelled: what the deadline was checked against
  double contraction_margin = std::numeric_limits<double>::quiet_NaN();  // Wdot(omega) - Wdot(u0)
  double lyapunov = 0.0;                // W (21)
  ThrustVec u_secondary;                // u_omega
  Vec6 disturbance_estimate = Vec6::Zero();  // inertial
  Vec6 integral = Vec6::Zero();
};

class Controller {
 public:
  explicit Controller(ControllerOptions options);
  ~Controller();
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  ControlOutput step(const ControlInput& in, Clock::time_point received);

  // Thruster health from the allocator: failed columns leave the model.
  void setHealth(const std::vector<bool>& healthy);
  const std::vector<bool>& health() const { return healthy_; }
  // Runs on the worker before each solve (tests inject a slow solve here).
  void setSolveHook(std::function<void(long long step)> hook);
  // Integral, observer, warm start and history back to the start.
  void reset();

  // The state a step depends on besides its input: replay restores it from
  // the log to start part-way through a run, and checks it at the seams.
  struct Snapshot {
    Vec6 integral = Vec6::Zero();               // the secondary law's, before the step
    Vec6 disturbance_estimate = Vec6::Zero();   // the observer's, before the step (inertial)
    bool have_prev = false;                     // x_prev: the state of the step before
    State x_prev = State::Zero();
    std::vector<double> warm;                   // the next solve's warm start; empty: none yet
    ThrustVec thrust_est;                        // the lagged thrust before the step (empty: zero)
  };
  Snapshot snapshot() const;
  // Returns false (and changes nothing) when the warm start has the wrong size.
  bool restore(const Snapshot& s);
  // The plan the last step's solve started from (or would have, at a
  // fallback); empty for PD and PID.
  const std::vector<double>& lastWarmStart() const { return warm_used_; }

  const ControllerOptions& options() const { return options_; }
  ControllerKind kind() const { return options_.kind; }
  int thrusters() const { return static_cast<int>(options_.s.cols()); }

  // Exact check of (18) on the first move (paper E12): nu^T S (u_omega - u0),
  // with a rounding tolerance. Public for tests.
  static double contractionMargin(const model::AllocMatrix& s, const State& x, const ThrustVec& u0,
                                  const ThrustVec& u_omega);
  // Whether u0 passes (18) in the configured form and tolerance (paper E17).
  static bool contractionHolds(const MpcOptions& mpc, const model::AllocMatrix& s, const State& x,
                               const ThrustVec& u0, const ThrustVec& u_omega);

 private:
  // One job and one result slot, allocated once: submitting does not allocate.
  struct Job {
    long long id = -1;
    MpcInput input;
    std::vector<double> warm;  // the plan the solve starts from
  };
  struct Result {
    long long id = -1;
    MpcSummary summary;
    std::vector<double> plan;
    Clock::time_point finished;  // a result finished after the deadline is never applied
  };

  void workerLoop();
  ThrustVec secondaryThrust(const Vec6& wrench, bool* saturated) const;
  ControlOutput fallback(ControlOutput out, StepStatus status, const char* detail);
  // warm_ <- plan shifted by one stage (the last stage repeated).
  void shiftInto(const std::vector<double>& plan);

  ControllerOptions options_;
  SecondaryLaw law_;
  DisturbanceObserver observer_;
  std::vector<bool> healthy_;
  model::AllocMatrix s_health_;
  Vec6 axis_share_ = Vec6::Ones();
  ThrustVec lower_, upper_;
  bool have_prev_ = false;
  bool neutral_ = false;  // the last step was neutral (reset() on entry)
  State x_prev_ = State::Zero();
  // The thrusters' lagged thrust, from the commands applied (the MPC's
  // thrust at x0 when it models the lag), and that lag over one period.
  ThrustVec thrust_est_;
  ThrusterLag lag_;
  // The warm start of the next solve: the plan of the last solve that
  // finished in time, shifted by one stage; after a step without one, the
  // previous warm start shifted again. A function of the recorded history,
  // so replay restores it exactly.
  bool have_warm_ = false;
  std::vector<double> warm_;
  std::vector<double> warm_used_;

  // Worker.
  std::unique_ptr<Mpc> mpc_;
  std::thread worker_;
  std::mutex mutex_;
  std::condition_variable job_cv_, done_cv_;
  Job job_;
  bool job_pending_ = false;
  Result result_;
  bool result_ready_ = false;
  std::vector<double> result_plan_;  // the control thread's copy
  long long running_id_ = -1;
  bool stop_ = false;
  std::atomic<bool> abort_{false};
  std::function<void(long long)> hook_;
};

}  // namespace holdfast::control
