// Google Benchmark targets behind `tools/holdfast bench`. Each solver
// benchmark replays the states of a recorded closed-loop transient (the
// nominal scenario, where solves are hardest) and times every solve, so the
// reported figures are per-step distributions: p50 and p99 as counters.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>

#include "common/config/overrides.h"
#include "common/config/setup.h"
#include "common/control/thruster_lag.h"
#include "common/model/allocation.h"
#include "common/model/plant.h"
#include "common/nav/eskf.h"
#include "common/sim/closed_loop.h"
#include "common/sim/metrics.h"
#include "tests/support/runs.h"
#ifdef HOLDFAST_HAVE_IPOPT
#include "tests/bench/ipopt_peer.h"
#endif
#ifdef HOLDFAST_HAVE_CALLGRIND
#include <valgrind/callgrind.h>
#endif

namespace {

using namespace holdfast;
using Clock = std::chrono::steady_clock;
using model::ThrustVec;
using model::Vec6;

std::string profile() { return std::string(HOLDFAST_SOURCE_DIR) + "/deploy/config/sasuv6.pbtxt"; }

config::LoadedConfig load(const std::string& controller, int horizon, double duration,
                          const std::string& mpc_extra = "") {
  config::RunOverrides o;
  o.controller = controller;
  o.horizon = horizon;
  o.duration_s = duration;
  o.deadline_ms = 0.0;  // a benchmark waits for every solve
  o.sensors = "ideal";    // the laws on the true state, thrust as commanded
  o.thrusters = "ideal";
  // "lag": the T200 thrusters, their lag in the plan (nz = 18), as the default job's.
  if (mpc_extra.find("lag") != std::string::npos) o.thrusters = "t200";
  config::LoadedConfig lc = config::loadForRun(profile(), "", o);
  if (!mpc_extra.empty()) {
    // "key=value;..." applied to control.mpc for variants.
    auto* m = lc.merged.mutable_control()->mutable_mpc();
    // The variants of the dense formulation run on TinySolver (the Riccati
    // step needs penalty bounds and analytic derivatives).
    if (mpc_extra.find("bounds=") != std::string::npos || mpc_extra.find("autodiff") != std::string::npos) {
      m->set_solver("tiny");
    }
    if (mpc_extra.find("bounds=ceres") != std::string::npos) m->set_bound_handling("ceres_bounds");
    if (mpc_extra.find("bounds=saturation") != std::string::npos) m->set_bound_handling("saturation");
    if (mpc_extra.find("autodiff") != std::string::npos) m->set_derivatives("autodiff");
    if (mpc_extra.find("problem") != std::string::npos) m->set_solver("problem");
    if (mpc_extra.find("tiny") != std::string::npos) m->set_solver("tiny");
    if (mpc_extra.find("riccati") != std::string::npos) m->set_solver("riccati");
    if (mpc_extra.find("riccati_qp") != std::string::npos) m->set_solver("riccati_qp");
    // The default job's input weight (it runs on realistic sensors) on the
    // ideal states: paper E18, where the printed Y's optimum chatters;
    // and its solver tolerance (realistic_function_tolerance).
    if (mpc_extra.find("y=realistic") != std::string::npos) {
      m->set_input_weight(m->realistic_input_weight());
      if (m->has_realistic_function_tolerance()) m->set_function_tolerance(m->realistic_function_tolerance());
    }
    config::validate(lc);
  }
  return lc;
}

// The states of a closed loop run with the same controller (cached per key);
// a variant that changes the cost ("y=realistic") runs its own closed loop,
// the solver variants share the profile's.
const std::vector<sim::StepRecord>& trajectory(const std::string& controller, int horizon, double duration,
                                               const std::string& variant) {
  static std::map<std::string, std::vector<sim::StepRecord>> cache;
  // What changes the closed loop: the cost's Y and the thrusters.
  std::string cost = variant.find("y=realistic") != std::string::npos ? "y=realistic" : "";
  if (variant.find("lag") != std::string::npos) cost += ";lag";
  const std::string key = controller + "/" + std::to_string(horizon) + "/" + std::to_string(duration) + "/" + cost;
  auto it = cache.find(key);
  if (it == cache.end()) {
    const sim::RunSetup setup = sim::makeRunSetup(load(controller, horizon, duration, cost).merged);
    it = cache.emplace(key, sim::runClosedLoop(setup).steps).first;
  }
  return it->second;
}

// Under `valgrind --tool=callgrind --collect-atstart=no` (tools/holdfast
// bench instructions): switches the counting of instructions on and off, so
// that only the replays' solves are counted. Outside valgrind a few no-op
// instructions.
void toggleCounting() {
#ifdef HOLDFAST_HAVE_CALLGRIND
  CALLGRIND_TOGGLE_COLLECT;
#endif
}

// The largest of non-negative figures; 0 for none.
double maxOf(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

void report(benchmark::State& state, std::vector<double> ms) {
  state.counters["p50_ms"] = sim::percentile(ms, 50);
  state.counters["p99_ms"] = sim::percentile(ms, 99);
  state.counters["max_ms"] = maxOf(ms);
  state.counters["solves"] = static_cast<double>(ms.size());
}

// The recorded states of one controller and horizon, as the solver's
// inputs: the secondary law's thrust (18) integrated along them.
struct Replay {
  Replay(const std::string& controller, int horizon, const std::string& variant)
      : duration(horizon >= 20 ? 6.0 : 10.0),
        steps(trajectory(controller, horizon, duration, variant)),
        o(config::controllerOptions(load(controller, horizon, duration, variant).merged)) {
    o.mpc.contraction = controller != "mpc";
    inputs = testing::mpcInputsAlong(steps, o, controller != "lmpc");
    if (o.mpc.thruster_time_constant_s > 0.0) {
      // The lagged thrust at each state, as the controller estimates it: its
      // filter over the thrust applied the period before.
      const control::ThrusterLag lag = control::ThrusterLag::over(o.sample_period_s, o.mpc.thruster_time_constant_s);
      model::ThrustVec est = model::ThrustVec::Zero(thrusters());
      for (size_t i = 0; i < steps.size(); ++i) {
        if (i > 0 && steps[i - 1].u_applied.size() == est.size()) est = lag.next(est, steps[i - 1].u_applied);
        inputs[i].thrust_now = est;
      }
    }
  }
  int thrusters() const { return static_cast<int>(o.s.cols()); }
  // Calls f(input, step) for every recorded state, in order.
  template <typename F>
  void each(F&& f) const {
    for (size_t i = 0; i < steps.size(); ++i) f(inputs[i], steps[i]);
  }
  double duration;
  const std::vector<sim::StepRecord>& steps;
  control::ControllerOptions o;
  std::vector<control::MpcInput> inputs;
};

// Solve the MPC problem at each recorded state; warm: from the previous
// solve's shifted plan (as the controller does), cold: from the secondary
// law's thrust held over the horizon.
void solverBench(benchmark::State& state, const std::string& controller, bool warm, const std::string& variant) {
  const int horizon = static_cast<int>(state.range(0));
  const Replay replay(controller, horizon, variant);
  const control::ControllerOptions& o = replay.o;
  double iters = 0, accepted = 0, final_cost = 0;
  std::vector<double> ms, per_iteration_ms;
  long long over_model = 0;
  for (auto _ : state) {
    control::Mpc mpc(o.model, replay.thrusters(), o.mpc);
    bool first = true;
    replay.each([&](const control::MpcInput& in, const sim::StepRecord&) {
      if (!warm || first) {
        mpc.setWarmStart(in.u_omega);
      } else {
        mpc.shiftWarmStart();
      }
      first = false;
      const auto t0 = Clock::now();
      toggleCounting();
      const control::MpcSummary sum = mpc.solve(in, nullptr);
      toggleCounting();
      ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      iters += sum.iterations;
      accepted += sum.accepted_steps;
      final_cost += sum.cost;
      if (sum.iterations > 0) per_iteration_ms.push_back(ms.back() / sum.iterations);
      // The lockstep deadline's model of this solve (docs/sil.md): how often the machine is slower.
      if (ms.back() > 1e3 * o.solve_time_model.at(sum.iterations, horizon, replay.thrusters())) ++over_model;
      benchmark::DoNotOptimize(sum.cost);
    });
  }
  report(state, ms);
  const double solves = static_cast<double>(ms.size());
  state.counters["iters_mean"] = iters / solves;
  state.counters["accepted_mean"] = accepted / solves;
  state.counters["cost_mean"] = final_cost / solves;
  state.counters["iter_p50_ms"] = sim::percentile(per_iteration_ms, 50);
  state.counters["iter_p90_ms"] = sim::percentile(per_iteration_ms, 90);
  state.counters["model_iter_ms"] = 1e3 * o.solve_time_model.at(1, horizon, replay.thrusters());
  state.counters["slower_than_model_pct"] = ms.empty() ? 0.0 : 100.0 * static_cast<double>(over_model) / static_cast<double>(ms.size());
}

#ifdef HOLDFAST_HAVE_IPOPT
// HOLDFAST_BENCH_QP's "second_start=1": each solve is also made from the
// secondary law's thrust held over the horizon, and the lower cost kept.
bool qp_trial_second_start = false;
void applyQpTrial(const std::string& trial, control::MpcOptions* o) {
  size_t at = 0;
  while (at < trial.size()) {
    size_t end = trial.find(';', at);
    if (end == std::string::npos) end = trial.size();
    const std::string item = trial.substr(at, end - at);
    at = end + 1;
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    const std::string key = item.substr(0, eq);
    char* stop = nullptr;
    const double value = eq == std::string::npos ? std::nan("") : std::strtod(item.c_str() + eq + 1, &stop);
    if (!std::isfinite(value) || stop == nullptr || *stop != '\0') {
      std::fprintf(stderr, "holdfast_bench: HOLDFAST_BENCH_QP: \"%s\" is not key=number\n", item.c_str());
      std::exit(2);
    }
    if (key == "qp_passes") {
      o->qp_passes = static_cast<int>(value);
    } else if (key == "max_iterations") {
      o->max_iterations = static_cast<int>(value);
    } else if (key == "initial_trust_region_radius") {
      o->initial_trust_region_radius = value;
    } else if (key == "second_start") {
      qp_trial_second_start = value != 0.0;
    } else {
      std::fprintf(stderr, "holdfast_bench: HOLDFAST_BENCH_QP: unknown key \"%s\"\n", key.c_str());
      std::exit(2);
    }
  }
}

// HOLDFAST_BENCH_IPOPT_CACHE (below): IPOPT's results, one line each,
// keyed by the solve's index and the start's exact bits, so a trial's
// solves that start where the cached ones did are read back and the rest
// (a changed solver's own starts) are solved and added.
class IpoptCache {
 public:
  IpoptCache(const char* path, int horizon, const std::string& variant) {
    if (path == nullptr) return;
    path_ = path;
    key_ = "holdfast-ipopt-cache-3 horizon=" + std::to_string(horizon) + " variant=" + (variant.empty() ? "-" : variant);
    if (std::FILE* in = std::fopen(path, "r")) {
      load(in);
      std::fclose(in);
    }
    out_ = std::fopen(path, "a");
    if (out_ == nullptr) {
      std::fprintf(stderr, "holdfast_bench: cannot write HOLDFAST_BENCH_IPOPT_CACHE=%s: %s\n", path, std::strerror(errno));
      std::exit(2);
    }
    if (!keyed_) std::fprintf(out_, "%s\n", key_.c_str());
  }
  ~IpoptCache() {
    if (out_ != nullptr) std::fclose(out_);
  }
  IpoptCache(const IpoptCache&) = delete;
  IpoptCache& operator=(const IpoptCache&) = delete;
  // IPOPT's result for solve `index` from `start`: the cache's, else solve().
  template <class Solve>
  bench::IpoptPeer::Result get(int index, const std::vector<double>& start, double* ms, Solve&& solve) {
    const Key k{index, hashOf(start)};
    if (const auto it = entries_.find(k); it != entries_.end()) {
      ++hits_;
      *ms = it->second.second;
      return it->second.first;
    }
    const auto t0 = Clock::now();
    const bench::IpoptPeer::Result r = solve();
    *ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    if (out_ != nullptr) {
      ++solved_;
      std::fprintf(out_, "%d %016llx %d %s %d %.17g %.6f %zu", index, static_cast<unsigned long long>(k.second), r.ok ? 1 : 0,
                   r.status.empty() ? "-" : r.status.c_str(), r.iterations, r.cost, *ms, r.plan.size());
      for (double x : r.plan) std::fprintf(out_, " %.17g", x);
      std::fprintf(out_, "\n");
      std::fflush(out_);
      entries_[k] = {r, *ms};
    }
    return r;
  }
  // What the run took from the cache and what it added (stderr, by ipoptPeer).
  void report() const {
    if (out_ != nullptr) std::fprintf(stderr, "holdfast_bench: HOLDFAST_BENCH_IPOPT_CACHE=%s: %lld read back, %lld solved and added\n",
                                      path_.c_str(), hits_, solved_);
  }

 private:
  using Key = std::pair<int, unsigned long long>;
  // FNV-1a over the start's bytes: equal starts, bit for bit, share a line.
  static unsigned long long hashOf(const std::vector<double>& x) {
    unsigned long long h = 1469598103934665603ull;
    for (double v : x) {
      unsigned char b[sizeof v];
      std::memcpy(b, &v, sizeof v);
      for (unsigned char c : b) h = (h ^ c) * 1099511628211ull;
    }
    return h;
  }
  void load(std::FILE* in) {
    char line[256] = {};
    if (std::fgets(line, sizeof line, in) == nullptr) return;  // empty: written afresh
    keyed_ = true;
    if (key_ + "\n" != line) {
      line[std::strcspn(line, "\n")] = '\0';
      std::fprintf(stderr, "holdfast_bench: HOLDFAST_BENCH_IPOPT_CACHE=%s holds another run (first line: %s), want \"%s\"\n",
                   path_.c_str(), line, key_.c_str());
      std::exit(2);
    }
    // Line by line: a line cut short (a run stopped while writing) is
    // refused, never read into the next one.
    char* text = nullptr;
    size_t capacity = 0;
    const auto damaged = [&] {
      std::free(text);
      torn(entries_.size());
    };
    while (getline(&text, &capacity, in) != -1) {
      bench::IpoptPeer::Result r;
      char status[128] = {};
      int index = 0, ok = 0, size = 0, used = 0;
      unsigned long long hash = 0;
      double ms = 0.0;
      const size_t length = std::strlen(text);
      if (length == 0 || text[length - 1] != '\n' ||
          std::sscanf(text, "%d %llx %d %127s %d %lf %lf %d%n", &index, &hash, &ok, status, &r.iterations, &r.cost, &ms, &size, &used) != 8 ||
          size < 0) {
        damaged();
      }
      r.ok = ok != 0;
      r.status = status;
      r.plan.resize(static_cast<size_t>(size));
      const char* at = text + used;
      for (double& x : r.plan) {
        char* stop = nullptr;
        x = std::strtod(at, &stop);
        if (stop == at) damaged();
        at = stop;
      }
      if (std::strspn(at, " \n") != std::strlen(at)) damaged();
      entries_[{index, hash}] = {r, ms};
    }
    std::free(text);
  }
  [[noreturn]] void torn(size_t good) const {
    std::fprintf(stderr, "holdfast_bench: HOLDFAST_BENCH_IPOPT_CACHE=%s is damaged after %zu good results (%s): delete it\n",
                 path_.c_str(), good, key_.c_str());
    std::exit(2);
  }
  std::string path_, key_;
  std::FILE* out_ = nullptr;
  bool keyed_ = false;
  std::map<Key, std::pair<bench::IpoptPeer::Result, double>> entries_;
  long long hits_ = 0, solved_ = 0;
};

// Issue #14's peer: IPOPT on the same NLP with the box and (18) as hard
// constraints, from the same states and the same warm start (Holdfast's
// shifted previous plan), in the same run. Holdfast is the shipped LBMPC;
// `variant` as load()'s.
void ipoptPeer(benchmark::State& state, const std::string& variant) {
  const int horizon = static_cast<int>(state.range(0));
  const Replay replay("lbmpc", horizon, variant);
  const control::ControllerOptions& o = replay.o;
  std::vector<double> ours_ms, ipopt_ms, ipopt_qp_ms, cost_ratio, ipopt_iterations, shift;
  bench::IpoptPeer::Violation worst;
  double ipopt_worst_violation = 0.0;
  std::map<std::string, int> statuses;
  long long failed = 0, qp_ipopt_failed = 0, first_move_violations = 0;
  // The constrained step (solver "riccati_qp") on its own warm start, from
  // the same states, against IPOPT from that same start.
  control::MpcOptions qp_options = o.mpc;
  qp_options.backend = control::SolverBackend::kRiccatiQp;
  // HOLDFAST_BENCH_QP="key=value;...": the constrained step's options
  // changed for a trial (qp_passes, max_iterations,
  // initial_trust_region_radius, second_start); the states are the same.
  if (const char* trial = std::getenv("HOLDFAST_BENCH_QP")) applyQpTrial(trial, &qp_options);
  std::vector<double> qp_ms, qp_cost_ratio, qp_shift;
  bench::IpoptPeer::Violation qp_worst;
  // HOLDFAST_BENCH_IPOPT_CSV=FILE: one row a solve (both solvers' common
  // costs, IPOPT's, iterations, terminations and times), for diagnosis.
  std::FILE* csv = nullptr;
  if (const char* path = std::getenv("HOLDFAST_BENCH_IPOPT_CSV")) {
    csv = std::fopen(path, "w");
    if (csv == nullptr) {
      // A bad path is the user's error: say so and stop (SkipWithError exits 0).
      std::fprintf(stderr, "holdfast_bench: cannot write HOLDFAST_BENCH_IPOPT_CSV=%s: %s\n", path, std::strerror(errno));
      std::exit(2);
    }
    std::fprintf(csv, "solve,ours_cost,qp_cost,ipopt_cost,ours_iterations,ours_shift_n,ours_termination,ipopt_status,"
                      "qp_iterations,qp_termination,ours_ms,qp_ms,ours_accepted,ipopt_qp_cost,ipopt_qp_status\n");
  }
  int solve_index = 0;
  const bool probe_misses = std::getenv("HOLDFAST_BENCH_IPOPT_PROBE") != nullptr;
  // HOLDFAST_BENCH_IPOPT_CACHE=FILE, for trying a change to Holdfast's
  // solvers: IPOPT's results (status, iterations, cost, time, plan), two a
  // solve (from the shipped solver's start, then from the constrained
  // step's), are kept there by solve and start. A run reads back those whose
  // start is bit for bit a cached one and solves and adds the rest, so a
  // trial (HOLDFAST_BENCH_QP) is scored against IPOPT from its own starts
  // and pays only for the solves where they differ. The cache is of one
  // NLP and one IPOPT: delete it when either changes. Its first line names
  // the horizon and variant; a cache of another, or a damaged one, is refused.
  IpoptCache cache(std::getenv("HOLDFAST_BENCH_IPOPT_CACHE"), horizon, variant);
  for (auto _ : state) {
    control::Mpc mpc(o.model, replay.thrusters(), o.mpc);
    control::Mpc qp(o.model, replay.thrusters(), qp_options);
    bench::IpoptPeer peer(o.model, replay.thrusters(), o.mpc);
    bool first = true;
    replay.each([&](const control::MpcInput& in, const sim::StepRecord&) {
      if (first) {
        mpc.setWarmStart(in.u_omega);
        qp.setWarmStart(in.u_omega);
      } else {
        mpc.shiftWarmStart();
        qp.shiftWarmStart();
      }
      first = false;
      control::MpcSummary qp_sum;
      const std::vector<double> qp_start = qp.plan();
      {
        const auto t0 = Clock::now();
        qp_sum = qp.solve(in, nullptr);
        if (qp_trial_second_start) {
          control::Mpc other(o.model, replay.thrusters(), qp_options);
          other.setWarmStart(in.u_omega);
          const control::MpcSummary os = other.solve(in, nullptr);
          if (os.usable && os.cost < qp_sum.cost) {
            qp.setPlan(other.plan());
            qp_sum = os;
          }
        }
        const control::MpcSummary& sum = qp_sum;
        qp_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        benchmark::DoNotOptimize(sum.cost);
        qp_shift.push_back(sum.feasibility_shift_n);
        const bench::IpoptPeer::Violation v = peer.violation(in, qp.plan());
        qp_worst.box_first = std::max(qp_worst.box_first, v.box_first);
        qp_worst.box_later = std::max(qp_worst.box_later, v.box_later);
        qp_worst.contraction = std::max(qp_worst.contraction, v.contraction);
      }
      const std::vector<double> start = mpc.plan();
      auto t0 = Clock::now();
      const control::MpcSummary sum = mpc.solve(in, nullptr);
      ours_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      // IPOPT from each solver's own start: the shipped solver's shifted
      // plan, and the constrained step's (the same rule, its own plans).
      // The NLP is not convex: in the transient the two starts lead IPOPT to
      // local minima up to 14 % apart (docs/controllers.md).
      const auto ipopt = [&](const std::vector<double>& from, std::vector<double>* ms) {
        double took = 0.0;
        bench::IpoptPeer::Result res = cache.get(solve_index, from, &took, [&] { return peer.solve(in, from); });
        ms->push_back(took);
        return res;
      };
      const bench::IpoptPeer::Result r = ipopt(start, &ipopt_ms);
      const bench::IpoptPeer::Result rq = ipopt(qp_start, &ipopt_qp_ms);
      benchmark::DoNotOptimize(sum.cost);
      ++statuses[r.status];
      if (csv != nullptr) {
        std::fprintf(csv, "%d,%.17g,%.17g,%.17g,%d,%.6g,%s,%s,%d,%s,%.6f,%.6f,%d,%.17g,%s\n", solve_index, peer.cost(in, mpc.plan()),
                     peer.cost(in, qp.plan()), r.ok ? r.cost : std::nan(""), sum.iterations, sum.feasibility_shift_n, sum.termination,
                     r.status.c_str(), qp_sum.iterations, qp_sum.termination, ours_ms.back(), qp_ms.back(), sum.accepted_steps,
                     rq.ok ? rq.cost : std::nan(""), rq.status.c_str());
      }
      ++solve_index;
      // Holdfast's plan whatever IPOPT did; the penalties' price is how far
      // solve() had to move the solution to make it feasible.
      shift.push_back(sum.feasibility_shift_n);
      const bench::IpoptPeer::Violation v = peer.violation(in, mpc.plan());
      worst.box_first = std::max(worst.box_first, v.box_first);
      worst.box_later = std::max(worst.box_later, v.box_later);
      worst.contraction = std::max(worst.contraction, v.contraction);
      if (v.box_first > 1e-9 || v.contraction > 1e-9) ++first_move_violations;
      if (rq.ok) {
        qp_cost_ratio.push_back(peer.cost(in, qp.plan()) / rq.cost);
        ipopt_worst_violation = std::max(ipopt_worst_violation, peer.violation(in, rq.plan).worst());
        // HOLDFAST_BENCH_IPOPT_PROBE=1: each constrained-step solve beyond 1 %
        // of IPOPT's cost is solved twice more, from IPOPT's solution and
        // from their common start with 500 iterations, to tell a solve
        // stopped by the iteration cap from another local minimum; and
        // IPOPT from the constrained step's solution, the other way round
        // (docs/controllers.md).
        if (probe_misses && qp_cost_ratio.back() > 1.01) {
          control::Mpc from_ipopt(o.model, replay.thrusters(), qp_options);
          from_ipopt.setPlan(rq.plan);
          const control::MpcSummary fs = from_ipopt.solve(in, nullptr);
          control::MpcOptions long_options = qp_options;
          long_options.max_iterations = 500;
          control::Mpc longer(o.model, replay.thrusters(), long_options);
          longer.setPlan(qp_start);
          const control::MpcSummary ls = longer.solve(in, nullptr);
          const bench::IpoptPeer::Result back = peer.solve(in, qp.plan());
          std::fprintf(stderr, "holdfast_bench: probe, solve %d: cost / IPOPT's %.5f (%d iterations, %s); from IPOPT's solution "
                       "%.5f (%d, %s); 500 iterations from the same start %.5f (%d, %s); IPOPT from this solution %.5f (%s)\n",
                       solve_index - 1, qp_cost_ratio.back(), qp_sum.iterations, qp_sum.termination,
                       peer.cost(in, from_ipopt.plan()) / rq.cost, fs.iterations, fs.termination,
                       peer.cost(in, longer.plan()) / rq.cost, ls.iterations, ls.termination,
                       back.ok ? back.cost / rq.cost : std::nan(""), back.status.c_str());
        }
      } else {
        ++qp_ipopt_failed;
      }
      if (!r.ok) {
        ++failed;
        return;
      }
      ipopt_iterations.push_back(r.iterations);
      cost_ratio.push_back(peer.cost(in, mpc.plan()) / r.cost);
      ipopt_worst_violation = std::max(ipopt_worst_violation, peer.violation(in, r.plan).worst());
    });
  }
  if (csv != nullptr) std::fclose(csv);
  cache.report();
  const double p50 = sim::percentile(ours_ms, 50), p99 = sim::percentile(ours_ms, 99);
  const double i50 = sim::percentile(ipopt_ms, 50), i99 = sim::percentile(ipopt_ms, 99);
  state.counters["p50_ms"] = p50;
  state.counters["p99_ms"] = p99;
  state.counters["ipopt_p50_ms"] = i50;
  state.counters["ipopt_p99_ms"] = i99;
  state.counters["ceres_over_ipopt_p50"] = p50 / i50;
  state.counters["ceres_over_ipopt_p99"] = p99 / i99;
  state.counters["ipopt_iterations_p50"] = sim::percentile(ipopt_iterations, 50);
  state.counters["cost_ratio_p50"] = sim::percentile(cost_ratio, 50);
  state.counters["cost_ratio_p99"] = sim::percentile(cost_ratio, 99);
  long long within = 0;
  for (double c : cost_ratio) within += c <= 1.01 ? 1 : 0;
  state.counters["cost_within_1pct_pct"] = cost_ratio.empty() ? 0.0 : 100.0 * static_cast<double>(within) / static_cast<double>(cost_ratio.size());
  state.counters["cost_ratio_max"] = maxOf(cost_ratio);
  state.counters["violation_max_n"] = worst.worst();
  state.counters["feasibility_shift_p99_n"] = sim::percentile(shift, 99);
  state.counters["feasibility_shift_max_n"] = maxOf(shift);
  state.counters["violation_first_box_n"] = worst.box_first;
  state.counters["violation_later_box_n"] = worst.box_later;
  state.counters["violation_contraction_n"] = worst.contraction;
  // Solves whose first move the controller's exact check would refuse (the
  // secondary law is applied instead: docs/controllers.md).
  state.counters["first_move_violations"] = static_cast<double>(first_move_violations);
  std::string label;
  for (const auto& [st, count] : statuses) label += (label.empty() ? "ipopt_status:" : ",") + st + "x" + std::to_string(count);
  state.SetLabel(label);
  state.counters["qp_p50_ms"] = sim::percentile(qp_ms, 50);
  state.counters["qp_p99_ms"] = sim::percentile(qp_ms, 99);
  state.counters["ipopt_qp_p50_ms"] = sim::percentile(ipopt_qp_ms, 50);
  state.counters["ipopt_qp_p99_ms"] = sim::percentile(ipopt_qp_ms, 99);
  state.counters["ipopt_qp_failed"] = static_cast<double>(qp_ipopt_failed);
  state.counters["qp_over_ipopt_p50"] = sim::percentile(qp_ms, 50) / sim::percentile(ipopt_qp_ms, 50);
  state.counters["qp_over_ipopt_p99"] = sim::percentile(qp_ms, 99) / sim::percentile(ipopt_qp_ms, 99);
  state.counters["qp_cost_ratio_p50"] = sim::percentile(qp_cost_ratio, 50);
  state.counters["qp_cost_ratio_p99"] = sim::percentile(qp_cost_ratio, 99);
  state.counters["qp_cost_ratio_max"] = maxOf(qp_cost_ratio);
  long long qp_within = 0;
  for (double c : qp_cost_ratio) qp_within += c <= 1.01 ? 1 : 0;
  state.counters["qp_cost_within_1pct_pct"] =
      qp_cost_ratio.empty() ? 0.0 : 100.0 * static_cast<double>(qp_within) / static_cast<double>(qp_cost_ratio.size());
  state.counters["qp_violation_max_n"] = qp_worst.worst();
  state.counters["qp_feasibility_shift_max_n"] = maxOf(qp_shift);
  state.counters["ipopt_violation_max_n"] = ipopt_worst_violation;
  state.counters["ipopt_failed"] = static_cast<double>(failed);
  state.counters["solves"] = static_cast<double>(ours_ms.size());
  state.counters["input_weight"] = o.mpc.input_weight;
}
// The profile's NLP on ideal sensors (the printed Y), and the same with the
// default job's Y (realistic_input_weight), states from its own closed loop.
void BM_IpoptPeer(benchmark::State& state) { ipoptPeer(state, ""); }
void BM_IpoptPeerRealisticY(benchmark::State& state) { ipoptPeer(state, "y=realistic"); }
BENCHMARK(BM_IpoptPeer)->Arg(5)->Arg(20)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_IpoptPeerRealisticY)->Arg(5)->Arg(20)->Iterations(1)->Unit(benchmark::kMillisecond);
#endif

void BM_LbmpcSolveWarm(benchmark::State& s) { solverBench(s, "lbmpc", true, ""); }
void BM_LbmpcSolveCold(benchmark::State& s) { solverBench(s, "lbmpc", false, ""); }
void BM_MpcSolveWarm(benchmark::State& s) { solverBench(s, "mpc", true, ""); }
void BM_LmpcSolveWarm(benchmark::State& s) { solverBench(s, "lmpc", true, ""); }
void BM_LbmpcSolveCeresBounds(benchmark::State& s) { solverBench(s, "lbmpc", true, "bounds=ceres"); }
void BM_LbmpcSolveSaturation(benchmark::State& s) { solverBench(s, "lbmpc", true, "bounds=saturation"); }
void BM_LbmpcSolveAutodiff(benchmark::State& s) { solverBench(s, "lbmpc", true, "autodiff"); }
void BM_LbmpcSolveCeresProblem(benchmark::State& s) { solverBench(s, "lbmpc", true, "problem"); }
// The baseline of issue #14: TinySolver's dense step on the same iterates.
void BM_LbmpcSolveTinyWarm(benchmark::State& s) { solverBench(s, "lbmpc", true, "tiny"); }
void BM_LbmpcSolveTinyCold(benchmark::State& s) { solverBench(s, "lbmpc", false, "tiny"); }
// The constrained step (solver "riccati_qp"): the box and (18) in every step.
void BM_LbmpcSolveQpWarm(benchmark::State& s) { solverBench(s, "lbmpc", true, "riccati_qp"); }
// The default job's solve on the true states: the T200 lag in the plan
// (the state augmented to nz = 18), Y = realistic_input_weight, the
// constrained step (its realistic_solver).
void BM_DefaultJobSolveWarm(benchmark::State& s) { solverBench(s, "lbmpc", true, "y=realistic;lag;riccati_qp"); }

BENCHMARK(BM_LbmpcSolveWarm)->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LbmpcSolveCold)->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MpcSolveWarm)->Arg(5)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LmpcSolveWarm)->Arg(5)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LbmpcSolveCeresBounds)->Arg(5)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LbmpcSolveSaturation)->Arg(5)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LbmpcSolveAutodiff)->Arg(5)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LbmpcSolveCeresProblem)->Arg(5)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LbmpcSolveTinyWarm)->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LbmpcSolveTinyCold)->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LbmpcSolveQpWarm)->Arg(5)->Arg(10)->Arg(20)->Arg(40)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DefaultJobSolveWarm)->Arg(5)->Arg(20)->Iterations(1)->Unit(benchmark::kMillisecond);

// The whole controller step of the PID law (bounded allocation included).
void BM_PidStep(benchmark::State& state) {
  const control::ControllerOptions o = config::controllerOptions(load("pid", 5, 10).merged);
  control::Controller c(o);
  const auto& steps = trajectory("pid", 5, 10.0, "");
  std::vector<double> ms;
  size_t k = 0;
  for (auto _ : state) {
    control::ControlInput in;
    in.step = static_cast<long long>(k);
    in.x = steps[k % steps.size()].x;
    const auto t0 = Clock::now();
    const control::ControlOutput out = c.step(in, t0);
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    benchmark::DoNotOptimize(out.thrust.data());
    ++k;
  }
  report(state, ms);
}
BENCHMARK(BM_PidStep)->Unit(benchmark::kMicrosecond);

// One full 60 s `sim` run of LBMPC, nominal, with the default 10 ms deadline:
// the default job (realistic sensors, T200 thrusters and their lag in the
// plan), with the shipped solver (the constrained step, realistic_solver)
// or (Riccati) the penalty step it replaced there.
void sim60s(benchmark::State& state, const char* solver) {
  config::RunOverrides o;
  o.controller = "lbmpc";
  config::LoadedConfig lc = config::loadForRun(profile(), "", o);
  if (solver != nullptr) {
    lc.merged.mutable_control()->mutable_mpc()->set_solver(solver);
    lc.merged.mutable_control()->mutable_mpc()->clear_realistic_solver();
  }
  const sim::RunSetup setup = sim::makeRunSetup(lc.merged);
  for (auto _ : state) {
    const sim::RunResult r = sim::runClosedLoop(setup);
    state.counters["realtime_factor"] = r.metrics.realtime_factor;
    state.counters["deadline_misses"] = static_cast<double>(r.metrics.deadline_misses);
    state.counters["solve_p99_ms"] = r.metrics.solve_ms_p99.value_or(0.0);
  }
}
void BM_Sim60s(benchmark::State& s) { sim60s(s, nullptr); }
void BM_Sim60sRiccati(benchmark::State& s) { sim60s(s, "riccati"); }
BENCHMARK(BM_Sim60s)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_Sim60sRiccati)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

int main(int argc, char** argv) {
#ifdef HOLDFAST_HAVE_IPOPT
  benchmark::AddCustomContext("ipopt_options", holdfast::bench::kIpoptOptions);
#endif
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

// The navigation filter's cost (issue #11): 60 s of a recorded closed loop
// (sensors realistic, T200), every control step's frame fed to a fresh
// filter and timed; per IMU sample = the step's time / its IMU samples.
void BM_NavigatorPerImuSample(benchmark::State& state) {
  config::RunOverrides o;
  o.controller = "lbmpc";
  o.duration_s = 60.0;
  const config::LoadedConfig lc = config::loadForRun(profile(), "", o);
  const sim::RunSetup setup = sim::makeRunSetup(lc.merged);
  // The frames the filter saw: the sensors re-run on the recorded truth.
  nav::SensorSimulator sensors(setup.sensors, setup.plant_options.internal_step_s);
  const model::Plant plant(setup.plant, setup.allocator.s, setup.plant_options);
  model::ThrusterBank bank(setup.esc);
  const sim::RunResult r = sim::runClosedLoop(setup);
  std::vector<nav::SensorFrame> frames;
  model::State x = r.steps.front().x;
  for (size_t k = 0; k < r.steps.size(); ++k) {
    const double t = static_cast<double>(k) * setup.plant_options.sample_period_s;
    frames.push_back(sensors.deliver(t));
    model::State next;
    const long long n0 = static_cast<long long>(k) * plant.substeps();
    plant.stepEsc(x, &bank, r.steps[k].esc_us, r.steps[k].tau_e, &next,
                  [&](int i, const model::State& xs, const model::State& xd) { sensors.observe(n0 + i, xs, xd); });
    x = next;
  }
  std::vector<double> per_imu_us, late_us;
  for (auto _ : state) {
    nav::Navigator navigator(setup.filter);
    for (size_t k = 0; k < frames.size(); ++k) {
      const auto t0 = Clock::now();
      const nav::NavEstimate e = navigator.step(static_cast<double>(k) * setup.plant_options.sample_period_s, frames[k]);
      const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
      benchmark::DoNotOptimize(e.eta);
      if (!frames[k].imu.empty() && navigator.initialised()) per_imu_us.push_back(us / static_cast<double>(frames[k].imu.size()));
      if (!frames[k].fix.empty() && navigator.initialised()) late_us.push_back(us);
    }
  }
  state.counters["per_imu_p50_us"] = sim::percentile(per_imu_us, 50);
  state.counters["per_imu_p99_us"] = sim::percentile(per_imu_us, 99);
  state.counters["per_imu_max_us"] = maxOf(per_imu_us);
  state.counters["late_fix_step_p99_us"] = sim::percentile(late_us, 99);
}
BENCHMARK(BM_NavigatorPerImuSample)->Iterations(1)->Unit(benchmark::kMillisecond);
