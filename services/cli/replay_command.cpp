// holdfast replay LOG --into-controller [--config FILE] [--tolerance X] [--plot]
// holdfast replay LOG --into-navigator [--config FILE] [--tolerance X] [--json]
// holdfast replay LOG --publish [--rate X] [--domain N] (services/cli/replay_publish.cpp)
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <algorithm>
#include <limits>
#include <map>
#include <optional>
#include <thread>

#include "common/config/loader.h"
#include "common/config/setup.h"
#include "common/control/thruster_lag.h"
#include "common/telemetry/schema.h"
#include "common/util/json.h"
#include "common/util/output_file.h"
#include "services/cli/commands.h"
#include "services/cli/dds_cli.h"
#include "services/cli/log_data.h"
#include "services/cli/replay.h"
#include "services/cli/run_common.h"
#include "services/common/log_channel.h"
#include "services/common/messages.h"
#include "services/common/nav_messages.h"

namespace holdfast::cli {

namespace {


const char* statusName(int s) { return control::toString(static_cast<control::StepStatus>(s)); }

// What one contiguous run of steps replayed to.
struct ChunkResult {
  long long compared = 0, beyond = 0, law_diffs = 0, replayed_deadline = 0, restarts = 0, warm_restored = 0;
  long long first_beyond = -1, max_du_step = -1;
  double max_du = 0.0, sum_du = 0.0, max_warm_diff = 0.0;
  std::map<std::string, long long> law_diff_reasons;
  std::vector<std::tuple<long long, double, model::ThrustVec, model::ThrustVec>> series;  // for --plot
  control::Controller::Snapshot end;  // the controller's state after the last step
  long long last_step = -1;
  double wall_s = 0.0;  // this chunk's own time (its thread's)
};

// What the controller was given at step k: the recorded navigation state
// (issue #11), or, in logs from before it, the plant's state (the truth it
// was given then). nullopt when the log has neither.
struct ControllerState {
  model::State x;
  bool valid = true;
  double t = 0.0;
};
std::optional<ControllerState> controllerState(const ControllerLog& c, long long k) {
  const auto& poses = c.navigation.empty() ? c.states : c.navigation;
  const auto it = poses.find(k);
  if (it == poses.end()) return std::nullopt;
  return ControllerState{it->second.x, it->second.valid, it->second.t};
}

// The thrusters' lagged thrust the controller held before step k: its
// filter over the applied thrust of steps up to k - 2 (it updates at each
// step with the previous one's), from the first recorded.
model::ThrustVec thrustEstimate(const ControllerLog& c, const control::ControllerOptions& co, long long k) {
  const int n = static_cast<int>(co.s.cols());
  model::ThrustVec est = model::ThrustVec::Zero(n);
  if (!(co.mpc.thruster_time_constant_s > 0.0)) return est;
  const control::ThrusterLag lag = control::ThrusterLag::over(co.sample_period_s, co.mpc.thruster_time_constant_s);
  for (const auto& [j, a] : c.actuators) {
    if (j > k - 2) break;
    est = lag.next(est, service::thrustOf(a, n));
  }
  return est;
}

// The controller's state before step k as the log recorded it, when the log
// holds everything it needs (else nullopt).
std::optional<control::Controller::Snapshot> recordedSnapshot(const ControllerLog& c, const control::ControllerOptions& co,
                                                              long long k, size_t plan_size, bool optimizer) {
  const auto& st = c.statuses;
  const auto now = st.find(k), before = st.find(k - 1);
  const auto x_prev = controllerState(c, k - 1);
  if (now == st.end() || before == st.end() || !x_prev || !x_prev->valid) return std::nullopt;
  if (c.commands.count(k - 1) == 0) return std::nullopt;
  // Not at or right after a neutral step (DISARMED, ESTOP, ...): the
  // controller restarts its state there, which the status does not record.
  const int neutral = static_cast<int>(control::StepStatus::kNeutral);
  if (now->second.status == neutral || before->second.status == neutral) return std::nullopt;
  control::Controller::Snapshot s;
  s.integral = service::vec6(now->second.integral);
  s.disturbance_estimate = service::vec6(before->second.disturbance_estimate);
  s.have_prev = true;
  s.x_prev = x_prev->x;
  s.thrust_est = thrustEstimate(c, co, k);
  if (optimizer) {
    if (now->second.warm_start.size() != plan_size) return std::nullopt;
    s.warm = now->second.warm_start;
  }
  return s;
}

double snapshotDifference(const control::Controller::Snapshot& a, const control::Controller::Snapshot& b) {
  double d = std::max({(a.integral - b.integral).cwiseAbs().maxCoeff(),
                       (a.disturbance_estimate - b.disturbance_estimate).cwiseAbs().maxCoeff(),
                       (a.x_prev - b.x_prev).cwiseAbs().maxCoeff()});
  if (a.have_prev != b.have_prev || a.warm.size() != b.warm.size()) return std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < a.warm.size(); ++i) d = std::max(d, std::abs(a.warm[i] - b.warm[i]));
  return d;
}

// Replays keys[begin, end) on a fresh controller, restored from `start` if given.
ChunkResult replayChunk(const control::ControllerOptions& co, const ControllerLog& c, const config::ScenarioSpec& sc,
                        const std::vector<long long>& keys, size_t begin, size_t end,
                        const std::optional<control::Controller::Snapshot>& start, const ReplayFlags& f,
                        bool force_recorded_misses) {
  ChunkResult r;
  const auto t0 = std::chrono::steady_clock::now();
  const int n = static_cast<int>(co.s.cols());
  auto controller = std::make_unique<control::Controller>(co);
  const bool optimizer = control::usesOptimizer(co.kind);
  const size_t plan_size = static_cast<size_t>(co.mpc.horizon) * static_cast<size_t>(n);
  const auto& commands = c.commands;
  const auto& actuators = c.actuators;
  const auto& healths = c.healths;
  const auto& statuses = c.statuses;
  const auto& disturbances = c.disturbances;
  long long last_processed = -2;
  if (start && begin < end) {
    controller->restore(*start);
    last_processed = keys[begin] - 1;
  }
  for (size_t i = begin; i < end; ++i) {
    const long long k = keys[i];
    const ControllerState st = *controllerState(c, k);
    const auto& cmd = commands.at(k);
    if (last_processed >= 0 && last_processed != k - 1 && commands.find(k - 1) == commands.end()) {
      // The recorded controller was gone and came back: a new process, fresh state.
      controller = std::make_unique<control::Controller>(co);
      ++r.restarts;
    }
    const bool continuing = last_processed == k - 1;
    if (const auto h = healths.find(k - 1); continuing && h != healths.end()) {
      std::vector<bool> mask(static_cast<size_t>(n));
      for (int j = 0; j < n; ++j) mask[static_cast<size_t>(j)] = h->second[static_cast<size_t>(j)];
      controller->setHealth(mask);
    }
    control::ControlInput in;
    in.step = k;
    in.time_s = st.t;
    in.x = st.x;
    in.state_valid = st.valid;
    const auto s = statuses.find(k);
    in.eta_d = s != statuses.end() ? service::vec6(s->second.eta_d) : sc.setpoint_eta;
    if (s != statuses.end()) {
      // Guidance: the reference over the horizon, as recorded.
      const auto& p = s->second.reference_preview;
      for (size_t j = 0; j + 6 <= static_cast<size_t>(p.size()); j += 6) {
        model::Vec6 r;
        for (size_t q = 0; q < 6; ++q) r(static_cast<int>(q)) = p[j + q];
        in.eta_preview.push_back(r);
      }
    }
    if (const auto dist = disturbances.find(k); dist != disturbances.end()) in.tau_e_inertial = service::vec6(dist->second);
    if (const auto a = actuators.find(k - 1); continuing && a != actuators.end()) {
      in.has_applied = true;
      in.u_applied = service::thrustOf(a->second, n);
    }
    const int rec_status = cmd.status;
    // The recorded vehicle mode: neutral steps are replayed neutral (the
    // supervisor's decision is an input here, like the setpoint).
    in.thrust_allowed = rec_status != static_cast<int>(control::StepStatus::kNeutral);
    in.force_fallback = force_recorded_misses && rec_status == static_cast<int>(control::StepStatus::kDeadlineMissed);
    const bool have_warm = optimizer && s != statuses.end() && s->second.warm_start.size() == plan_size;
    if (have_warm) {
      const auto mine = controller->snapshot();
      if (mine.warm.size() == plan_size) {
        for (size_t j = 0; j < plan_size; ++j) r.max_warm_diff = std::max(r.max_warm_diff, std::abs(mine.warm[j] - s->second.warm_start[j]));
      }
    }
    if (in.force_fallback) {
      ++r.replayed_deadline;
      // A recorded deadline miss: the secondary law, and the warm start as recorded.
      if (have_warm) {
        auto snap = controller->snapshot();
        snap.warm = s->second.warm_start;
        controller->restore(snap);
        ++r.warm_restored;
      }
    }
    const control::ControlOutput out = controller->step(in, std::chrono::steady_clock::now());
    last_processed = k;

    const model::ThrustVec rec = service::thrustOf(cmd.thrust, n);
    const double du = (out.thrust - rec).cwiseAbs().maxCoeff();
    ++r.compared;
    r.sum_du += du;
    if (du > r.max_du) {
      r.max_du = du;
      r.max_du_step = k;
    }
    if (du > f.tolerance) {
      ++r.beyond;
      if (r.first_beyond < 0) r.first_beyond = k;
    }
    if (static_cast<int>(out.law) != cmd.law || static_cast<int>(out.status) != rec_status) {
      ++r.law_diffs;
      ++r.law_diff_reasons[std::string("recorded ") + statusName(rec_status) + ", replayed " + control::toString(out.status)];
    }
    if (f.plot) r.series.emplace_back(k, st.t, rec, out.thrust);
  }
  r.end = controller->snapshot();
  r.last_step = last_processed;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

// The recorded sensor samples into a fresh navigation filter, step by step,
// each estimate compared with the recorded one; the replayed estimates then
// take the recorded ones' place as the controller's input. Returns the
// report as JSON fields ("key":value,...) and prints it unless --json.
struct NavigatorReplay {
  long long steps = 0;
  double max_abs_eta = 0.0, max_abs_nu = 0.0, max_abs_cov = 0.0;
  long long beyond = 0, first_beyond = -1;
};

int intoNavigator(const ReplayFlags& f, LogData* d, NavigatorReplay* out) {
  if (d->sensors.empty() || d->steps->navigation().empty()) {
    std::fprintf(stderr, "holdfast replay: --into-navigator: %s has no sensor samples (a log recorded with sensors "
                         "\"ideal\", or before issue #11)\n", f.log.c_str());
    return 2;
  }
  nav::FilterOptions fo;
  double dt = 0.02;
  try {
    const config::LoadedConfig lc = f.config_file.empty()
                                        ? config::loadConfigText(d->run.config_text(), f.log + " (recorded configuration)")
                                        : config::loadConfig(f.config_file);
    fo = config::filterOptions(lc.merged);
    dt = lc.merged.control().sample_period_s();
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "holdfast replay: %s\n", e.what());
    return 2;
  }
  nav::Navigator navigator(fo);
  std::vector<msg::NavigationState> replayed;
  for (const auto& [k, rec] : d->steps->navigation()) {
    nav::SensorFrame frame;
    if (const auto it = d->sensors.find(k); it != d->sensors.end()) {
      for (const auto& m : it->second.imu) service::addToFrame(m, &frame);
      for (const auto& m : it->second.attitude) service::addToFrame(m, &frame);
      for (const auto& m : it->second.depth) service::addToFrame(m, &frame);
      for (const auto& m : it->second.dvl) service::addToFrame(m, &frame);
      for (const auto& m : it->second.fix) service::addToFrame(m, &frame);
    }
    msg::NavigationState m = service::toMessage(navigator.step(static_cast<double>(k) * dt, frame), k);
    m.state_stamp_ns(rec.state_stamp_ns());
    double d_eta = 0, d_nu = 0, d_cov = 0;
    for (size_t i = 0; i < 6; ++i) {
      d_eta = std::max(d_eta, std::abs(m.eta()[i] - rec.eta()[i]));
      d_nu = std::max(d_nu, std::abs(m.nu()[i] - rec.nu()[i]));
    }
    for (size_t i = 0; i < 144; ++i) d_cov = std::max(d_cov, std::abs(m.covariance()[i] - rec.covariance()[i]));
    if (m.initialised() != rec.initialised()) d_eta = std::numeric_limits<double>::infinity();
    out->max_abs_eta = std::max(out->max_abs_eta, d_eta);
    out->max_abs_nu = std::max(out->max_abs_nu, d_nu);
    out->max_abs_cov = std::max(out->max_abs_cov, d_cov);
    if (std::max({d_eta, d_nu, d_cov}) > f.tolerance) {
      ++out->beyond;
      if (out->first_beyond < 0) out->first_beyond = k;
    }
    ++out->steps;
    replayed.push_back(m);
  }
  for (const auto& m : replayed) d->steps->add(m);  // the controller acts on these now
  if (!f.json) {
    std::printf("replay of %s into the navigator: %lld steps, max |d eta| %.3g, max |d nu| %.3g, max |d covariance| %.3g; "
                "%lld beyond %g%s\n", f.log.c_str(), out->steps, out->max_abs_eta, out->max_abs_nu, out->max_abs_cov,
                out->beyond, f.tolerance, out->beyond == 0 ? ": the filter reproduces the recorded estimates" : "");
  }
  return 0;
}

int intoController(const ReplayFlags& f, const LogData& d, double read_s, const NavigatorReplay* nav_replay = nullptr) {
  // The configuration: the one recorded in the log, or a changed one.
  config::LoadedConfig loaded;
  const config::LoadedConfig* lcp = &loaded;
  const bool recorded = f.config_file.empty();
  try {
    if (recorded) {
      if (!d.have_run || d.run.config_text().empty()) {
        std::fprintf(stderr, "holdfast replay: the log has no recorded configuration; give --config FILE\n");
        return 2;
      }
      if (d.run_config) {
        lcp = d.run_config.get();  // readLog loaded it, under the same name
      } else {
        loaded = config::loadConfigText(d.run.config_text(), f.log + " (recorded configuration)");  // the error
      }
    } else {
      loaded = config::loadConfig(f.config_file);
    }
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "holdfast replay: %s\n", e.what());
    return 2;
  }
  const config::LoadedConfig& lc = *lcp;
  control::ControllerOptions co;
  try {
    co = config::controllerOptions(lc.merged);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "holdfast replay: %s\n", e.what());
    return 2;
  }
  const int n = static_cast<int>(co.s.cols());
  if (d.thrusters_from.empty()) {
    std::fprintf(stderr, "holdfast replay: %s has neither run metadata (holdfast.run) nor thrust commands: how many "
                         "thrusters it drove is unknown, and nothing it recorded can be compared\n", f.log.c_str());
    return 2;
  }
  if (n != d.thrusters) {
    std::fprintf(stderr, "holdfast replay: the configuration has %d thrusters, the log %d (from %s)\n", n, d.thrusters,
                 d.thrusters_from.c_str());
    return 2;
  }
  if (!recorded && f.jobs > 1) {
    std::fprintf(stderr, "holdfast replay: --jobs %d: a changed configuration replays on one thread (the recorded "
                         "controller state that later chunks would start from belongs to the recorded tuning)\n", f.jobs);
    return 2;
  }
  // The solver stops on iterations, so its result does not depend on the
  // machine. How the log's own deadline misses were decided is in its
  // recorded configuration: a lockstep run with lockstep_deadline
  // "modelled" (docs/sil.md) decided them on the modelled clock, and replay
  // decides them the same way, so a changed configuration that solves
  // slower shows its misses. Otherwise (real time, lockstep_deadline
  // "wall", logs from before issue #10) they were the wall clock's: replay
  // waits for every solve and applies the fallback where the log says one was.
  bool recorded_modelled = false;
  if (d.have_run && d.run.mode() == "sil") {
    try {
      const auto modelled = [](const config::Config& c) {
        return c.control().mpc().has_lockstep_deadline() &&
               config::lockstepDeadlineClock(c) == control::DeadlineClock::kModelled;
      };
      recorded_modelled = recorded          ? modelled(lc.merged)
                          : d.run_config ? modelled(d.run_config->merged)  // readLog loaded it
                                         : modelled(config::loadConfigText(d.run.config_text(), f.log + " (recorded configuration)").merged);
    } catch (const config::ConfigError&) {
      recorded_modelled = false;  // an unreadable recorded config: treat its misses as recorded facts
    }
  }
  const bool force = !(recorded_modelled && config::lockstepDeadlineClock(lc.merged) == control::DeadlineClock::kModelled);
  if (force) {
    co.deadline_s = 0.0;
  } else {
    co.deadline_clock = control::DeadlineClock::kModelled;
  }
  const config::ScenarioSpec sc = config::scenario(lc.merged, "");
  const bool optimizer = control::usesOptimizer(co.kind);
  const size_t plan_size = static_cast<size_t>(co.mpc.horizon) * static_cast<size_t>(n);

  const ControllerLog& logged = d.controller;
  std::vector<long long> keys;  // the steps the controller answered
  for (const auto& [k, cmd] : logged.commands) {
    if (controllerState(logged, k)) keys.push_back(k);
  }
  // With the recorded configuration the run splits into chunks, each started
  // from the controller state the log recorded there, and the seams are
  // checked: the state the chunk before ended in must be the recorded one.
  int jobs = f.jobs > 0 ? f.jobs : (recorded ? static_cast<int>(std::max(1u, std::min(2u, std::thread::hardware_concurrency()))) : 1);
  // The chunks are cut for equal work, not equal steps: the transient's
  // solves take many more iterations than the hold's, so the first of two
  // equal halves took the longest. A step's work is taken as its recorded
  // iterations plus the rest of a step in iterations' worth, so the cuts,
  // and with them the result, do not depend on the machine. The rest: 0.8
  // (issue #14, the default job at realistic_function_tolerance 1e-6: a
  // solve of 2 iterations took 0.0404 ms and one of 3 0.0596 ms in `holdfast
  // sim`, so 0.019 ms an iteration and 0.002 ms besides; the replay's step
  // took 0.061 ms on one thread, 2.35 iterations on average). It was 2, and
  // the second chunk took 0.122 s against the first's 0.088-0.091 s.
  constexpr double kStepWorkInIterations = 0.8;
  std::vector<double> work(keys.size() + 1, 0.0);  // work[i]: before keys[i]
  for (size_t i = 0; i < keys.size(); ++i) {
    const auto st = logged.statuses.find(keys[i]);
    work[i + 1] = work[i] + kStepWorkInIterations + (st == logged.statuses.end() ? 0.0 : std::max(0, st->second.iterations));
  }
  std::vector<size_t> cuts{0};
  std::vector<std::optional<control::Controller::Snapshot>> starts{std::nullopt};
  for (int j = 1; j < jobs; ++j) {
    const double share = work.back() * j / jobs;
    const size_t even = static_cast<size_t>(std::lower_bound(work.begin(), work.end(), share) - work.begin());
    for (size_t i = std::max(cuts.back() + 1, even); i < keys.size(); ++i) {
      if (auto s = recordedSnapshot(logged, co, keys[i], plan_size, optimizer); s && keys[i - 1] == keys[i] - 1) {
        cuts.push_back(i);
        starts.push_back(std::move(s));
        break;
      }
    }
  }
  cuts.push_back(keys.size());
  const size_t chunks = cuts.size() - 1;

  const auto t0 = std::chrono::steady_clock::now();
  std::vector<ChunkResult> parts(chunks);
  {
    std::vector<std::thread> threads;
    for (size_t c = 1; c < chunks; ++c) {
      threads.emplace_back([&, c] { parts[c] = replayChunk(co, logged, sc, keys, cuts[c], cuts[c + 1], starts[c], f, force); });
    }
    parts[0] = replayChunk(co, logged, sc, keys, cuts[0], cuts[1], starts[0], f, force);
    for (auto& t : threads) t.join();
  }
  // Merge, and check the seams.
  long long compared = 0, beyond = 0, law_diffs = 0, replayed_deadline = 0, restarts = 0, warm_restored = 0;
  long long first_beyond = -1, max_du_step = -1;
  double max_du = 0.0, sum_du = 0.0, max_warm_diff = 0.0, max_seam_diff = 0.0;
  std::map<std::string, long long> law_diff_reasons;
  std::vector<std::tuple<long long, double, model::ThrustVec, model::ThrustVec>> series;
  for (size_t c = 0; c < chunks; ++c) {
    ChunkResult& p = parts[c];
    compared += p.compared;
    beyond += p.beyond;
    law_diffs += p.law_diffs;
    replayed_deadline += p.replayed_deadline;
    restarts += p.restarts;
    warm_restored += p.warm_restored;
    if (first_beyond < 0) first_beyond = p.first_beyond;
    if (p.max_du > max_du) {
      max_du = p.max_du;
      max_du_step = p.max_du_step;
    }
    sum_du += p.sum_du;
    max_warm_diff = std::max(max_warm_diff, p.max_warm_diff);
    for (const auto& [r, n_r] : p.law_diff_reasons) law_diff_reasons[r] += n_r;
    series.insert(series.end(), std::make_move_iterator(p.series.begin()), std::make_move_iterator(p.series.end()));
    if (c + 1 < chunks) {
      const double seam = snapshotDifference(p.end, *starts[c + 1]);
      max_seam_diff = std::max(max_seam_diff, seam);
      if (seam > f.tolerance) {
        ++beyond;
        if (first_beyond < 0 || keys[cuts[c + 1]] < first_beyond) first_beyond = keys[cuts[c + 1]];
      }
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const auto& states = logged.states;
  const double sim_s = states.empty() ? 0.0 : states.rbegin()->second.t - states.begin()->second.t;

  std::string plot_path;
  if (f.plot && !series.empty()) {
    const std::string base = f.log.substr(0, f.log.rfind(".lcm"));
    const std::string csv = base + ".replay.csv";
    OutputFile file(csv);
    std::ostream& out = file.stream();
    out << "step,t";
    for (int i = 0; i < n; ++i) out << ",recorded_" << i;
    for (int i = 0; i < n; ++i) out << ",replayed_" << i;
    out << "\n";
    for (const auto& [k, t, rec, rep] : series) {
      out << k << "," << t;
      for (int i = 0; i < n; ++i) out << "," << rec(i);
      for (int i = 0; i < n; ++i) out << "," << rep(i);
      out << "\n";
    }
    file.commit();
    plot_path = base + ".replay.png";
    const std::string cmd = "'" + pythonInterpreter() + "' '" + sourcePath("tools/plot_replay.py") + "' '" + csv + "' '" +
                            plot_path + "' '" + (recorded ? std::string("recorded configuration") : f.config_file) + "'";
    if (std::system(cmd.c_str()) != 0) {
      std::fprintf(stderr, "holdfast replay: the comparison plot failed\n");
      plot_path.clear();
    }
  }

  const bool ok = beyond == 0 && (nav_replay == nullptr || nav_replay->beyond == 0);
  // A build that changed the solver's arithmetic moves commands at rounding
  // level (docs/telemetry.md): say so where it shows.
  const std::string recorded_build = d.have_run ? d.run.version() : "";
  const bool same_build = recorded_build == service::buildVersion();
  if (f.json) {
    JsonWriter j;
    j.beginObject();
    j.field("log", f.log).field("config", recorded ? std::string("recorded") : f.config_file);
    j.field("steps_compared", compared).field("tolerance", f.tolerance).field("max_abs_du", max_du);
    j.field("max_abs_du_step", max_du_step).field("mean_abs_du", compared ? sum_du / static_cast<double>(compared) : 0.0);
    j.field("steps_beyond_tolerance", beyond).field("first_step_beyond_tolerance", first_beyond);
    j.field("law_differences", law_diffs).field("replayed_deadline_fallbacks", replayed_deadline);
    j.field("controller_restarts", restarts).field("warm_starts_restored", warm_restored);
    j.field("max_abs_warm_start_difference", max_warm_diff).field("chunks", static_cast<long long>(chunks));
    j.field("max_seam_state_difference", max_seam_diff);
    j.key("chunk_wall_s").beginArray();
    for (const auto& p : parts) j.value(p.wall_s);
    j.endArray();
    j.field("recorded_build", recorded_build).field("this_build", std::string(service::buildVersion()));
    j.field("same_build", same_build);
    j.key("law_difference_reasons").beginObject();
    for (const auto& [r, c] : law_diff_reasons) j.field(r, c);
    j.endObject();
    j.field("wall_s", wall).field("sim_s", sim_s).field("realtime_factor", wall > 0 ? sim_s / wall : 0.0);
    j.field("read_s", read_s);  // reading the log, before the loop (wall_s)
    if (nav_replay != nullptr) {
      j.key("navigator").beginObject();
      j.field("steps_compared", nav_replay->steps).field("max_abs_eta_difference", nav_replay->max_abs_eta);
      j.field("max_abs_nu_difference", nav_replay->max_abs_nu).field("max_abs_covariance_difference", nav_replay->max_abs_cov);
      j.field("steps_beyond_tolerance", nav_replay->beyond).field("first_step_beyond_tolerance", nav_replay->first_beyond);
      j.endObject();
    }
    j.field("plot", plot_path).field("within_tolerance", ok && (nav_replay == nullptr || nav_replay->beyond == 0));
    j.endObject();
    std::cout << j.str() << "\n";
  } else {
    std::printf("replay of %s into the controller (%s)\n", f.log.c_str(),
                recorded ? "the recorded configuration" : f.config_file.c_str());
    std::printf("  steps compared          %lld (%.1f s simulated) in %.3f s: %.0fx real time (the log read in %.3f s)\n",
                compared, sim_s, wall, wall > 0 ? sim_s / wall : 0.0, read_s);
    std::printf("  max |du|                %.3g N (step %lld), mean %.3g N\n", max_du, max_du_step,
                compared ? sum_du / static_cast<double>(compared) : 0.0);
    std::printf("  beyond %.0e N           %lld steps%s\n", f.tolerance, beyond,
                first_beyond >= 0 ? (", first at step " + std::to_string(first_beyond)).c_str() : "");
    std::printf("  recorded deadline misses replayed as the fallback they were: %lld (warm start restored as recorded)\n",
                replayed_deadline);
    if (optimizer) std::printf("  max |warm start - recorded| %.3g N\n", max_warm_diff);
    if (chunks > 1) {
      std::printf("  %zu chunks in parallel, each from the recorded controller state; max seam difference %.3g\n", chunks,
                  max_seam_diff);
    }
    std::printf("  steps where the law or status differs: %lld\n", law_diffs);
    for (const auto& [r, c] : law_diff_reasons) std::printf("    %lld x %s\n", c, r.c_str());
    if (restarts) std::printf("  the recorded controller restarted %lld time(s); replayed from a fresh state\n", restarts);
    if (!plot_path.empty()) std::printf("  comparison plot: %s\n", plot_path.c_str());
    if (!same_build) {
      std::printf("  recorded by Holdfast %s, replayed by %s: where the builds' solver arithmetic differs, commands "
                  "move at rounding level (compare with --tolerance 1e-6)\n",
                  recorded_build.empty() ? "(unknown)" : recorded_build.c_str(), service::buildVersion());
    }
    std::printf("  result: %s\n", ok ? "the controller reproduces the recorded commands" :
                                       (recorded ? "DIFFERENT from the recorded commands" : "the new configuration acts differently (above)"));
  }
  return ok ? 0 : 1;
}

int runReplay(const ReplayFlags& f, ReplayPublisher publisher) {
  if ((f.into_controller || f.into_navigator) == f.publish) {
    std::fprintf(stderr, "holdfast replay: give exactly one of --into-controller, --into-navigator and --publish\n");
    return 2;
  }
  if (!(f.tolerance >= 0.0) || !std::isfinite(f.tolerance)) {
    std::fprintf(stderr, "holdfast replay: --tolerance %g: must be a finite number >= 0\n", f.tolerance);
    return 2;
  }
  // holdfast-cli links no Fast DDS: --publish is holdfast-cli-dds's, before the log is read.
  if (f.publish && publisher == nullptr) return runInDdsCli();
  // The decoded log lives to the end of the process, which exits right
  // after: freeing its tens of thousands of map nodes took 2 ms of the
  // 0.13 s command (issue #14). One object, reachable from here, so no
  // sanitizer counts it as a leak.
  static LogData* const kept = new LogData;
  LogData& d = *kept;
  d = LogData{};
  double read_s = 0.0;  // reading and decoding the log
  telemetry::quietProtobufLogs();  // damage is reported below, once
  ReadOptions ro;
  try {
    ro.sensors = f.into_navigator;  // only the navigator's replay reads the samples
    ro.controller_only = f.into_controller && !f.into_navigator;  // the rest wants the whole messages
    ro.check_schema = false;
    const auto read_start = std::chrono::steady_clock::now();
    d = readLog(f.log, ro);
    read_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - read_start).count();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "holdfast replay: %s\n", e.what());
    return 2;
  }
  bool damaged = false;
  for (const auto& r : d.reports) damaged = damaged || r.bytes_skipped > 0 || r.torn_tail;
  if (damaged) std::fprintf(stderr, "holdfast replay: the log is damaged:\n%s", describeReports(d).c_str());
  const bool no_states = ro.controller_only ? d.controller.states.empty() : d.steps->states().empty();
  if (!d.readable() || no_states) {
    std::fprintf(stderr, "holdfast replay: nothing to replay in %s\n", f.log.c_str());
    return 1;
  }
  if (f.into_navigator) {
    NavigatorReplay nr;
    if (const int rc = intoNavigator(f, &d, &nr); rc != 0) return rc;
    d.controller = ControllerLog::of(*d.steps);  // with the replayed estimates
    const int rc = intoController(f, d, read_s, &nr);
    return rc == 0 && nr.beyond > 0 ? 1 : rc;
  }
  return f.into_controller ? intoController(f, d, read_s) : publisher(f, d);
}

}  // namespace

void addReplayCommand(CLI::App& root, std::vector<Command>& out, ReplayPublisher publisher) {
  auto f = std::make_shared<ReplayFlags>();
  CLI::App* r = root.add_subcommand(
      "replay", "Feed a log into the controller and compare its commands with the recorded ones, or re-publish the "
                "recorded topics on DDS");
  r->add_option("log", f->log, "Log file")->required();
  r->add_flag("--into-controller", f->into_controller, "Run the controller in-process on the recorded inputs");
  r->add_flag("--into-navigator", f->into_navigator,
              "Run the navigation filter on the recorded sensor samples, then the controller on its estimates");
  r->add_flag("--publish", f->publish, "Re-publish the recorded inputs of the controller on DDS");
  r->add_option("--config", f->config_file, "A changed configuration (default: the one recorded in the log)");
  r->add_option("--tolerance", f->tolerance, "Largest |du| (N) that counts as the same command")->capture_default_str();
  r->add_flag("--plot", f->plot, "Write a comparison plot (recorded and replayed thrust)");
  r->add_flag("--json", f->json, "One JSON object");
  r->add_option("--jobs", f->jobs, "--into-controller: threads (default: 2 with the recorded configuration, else 1)")
      ->check(CLI::Range(1, 64));
  r->add_option("--rate", f->rate, "--publish: times real time")->capture_default_str();
  r->add_option("--domain", f->domain, "--publish: DDS domain id (default 0)")->check(CLI::Range(0, 232));
  r->add_option("--dds-profile", f->dds_profile, "--publish: Fast DDS QoS XML");
  r->add_option("--secure", f->secure_dir, "--publish: DDS Security directory from deploy/security/make-pki");
  r->add_option("--identity", f->identity, "--publish: DDS participant name and security identity")->capture_default_str();
  out.push_back({r, [f, publisher] { return runReplay(*f, publisher); }});
}

}  // namespace holdfast::cli
