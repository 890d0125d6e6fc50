// Lockstep is reproducible on a loaded machine (issue #10): the same config
// and seed give the same trajectory and the same summary whether or not a
// CPU hog runs on every core, and the log replays into the controller
// without special flags. No wall-clock decision may enter the lockstep path.
#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <thread>
#include <vector>

#include "tests/support/json_flat.h"
#include "tests/support/process.h"
#include "tests/support/sil_run.h"
#include "tests/support/temp_dir.h"

namespace holdfast {
namespace {

using testing::Csv;
using testing::number;
using testing::readCsv;
using testing::SilRun;

// One busy thread per core, at normal priority, for as long as it lives.
class CpuHog {
 public:
  explicit CpuHog(unsigned threads) {
    for (unsigned i = 0; i < threads; ++i) {
      threads_.emplace_back([this] {
        volatile unsigned long long x = 0;
        while (!stop_.load(std::memory_order_relaxed)) x = x + 1;
      });
    }
  }
  ~CpuHog() {
    stop_ = true;
    for (auto& t : threads_) t.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

// Summary fields that are allowed to differ: wall-clock figures, timing
// percentiles, run ids and paths (and the process ids, CPU times and stage
// times of the per-process records). Everything else must be identical.
bool mayDiffer(const std::string& path) {
  const std::string leaf = path.substr(path.find_last_of('.') + 1);
  static const std::set<std::string> kLeaves = {"wall_s", "realtime_factor", "run_id", "output_dir", "log",
                                                "domain", "pid", "cpu_s"};
  if (kLeaves.count(leaf) != 0) return true;
  const auto ends = [&](const std::string& suffix) {
    return leaf.size() >= suffix.size() && leaf.compare(leaf.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  // The services' stage times (issue #14: microseconds from the state's
  // stamp) are wall-clock figures too; their sample counts are not.
  return ends("_p50") || ends("_p99") || ends("_ms") || ends("_us") || leaf == "over_100ms";
}

TEST(Determinism, ADefaultRunUnderACpuHogOnEveryCoreEqualsOneOnAQuietMachine) {
  testing::TempDir runs;
  const std::string args = "--seed 42";  // the default job: sasuv6, nominal, LBMPC, 60 s, 10 ms deadline
  const SilRun quiet = testing::sil(runs, args);
  ASSERT_EQ(quiet.exit_code, 0) << quiet.report();
  SilRun loaded;
  {
    const unsigned cores = std::max(2u, std::thread::hardware_concurrency());
    CpuHog hog(cores);
    loaded = testing::sil(runs, args);
  }
  ASSERT_EQ(loaded.exit_code, 0) << loaded.report();
  std::printf("quiet: %.1fx real time, loaded (%u busy threads): %.1fx\n", number(quiet.json, "realtime_factor"),
              std::max(2u, std::thread::hardware_concurrency()), number(loaded.json, "realtime_factor"));

  // sim.csv: every column but the wall-clock ones (*_ms), every step.
  const Csv a = readCsv(quiet.csv), b = readCsv(loaded.csv);
  ASSERT_EQ(a.rows.size(), 3000u);
  std::string why;
  EXPECT_GT(testing::compareCsvButTimings(a, b, &why), 3000 * 40) << why;

  // The summary: every field but wall time, timing percentiles, ids and paths.
  const auto fa = testing::JsonFlattener::flatten(quiet.json), fb = testing::JsonFlattener::flatten(loaded.json);
  std::vector<std::string> differ;
  for (const auto& [path, value] : fa) {
    if (mayDiffer(path)) continue;
    const auto it = fb.find(path);
    if (it == fb.end() || it->second != value) differ.push_back(path + ": " + value + " vs " + (it == fb.end() ? "missing" : it->second));
  }
  for (const auto& [path, value] : fb) {
    if (!mayDiffer(path) && fa.count(path) == 0) differ.push_back(path + ": missing vs " + value);
  }
  std::string list;
  for (const auto& d : differ) list += "  " + d + "\n";
  EXPECT_TRUE(differ.empty()) << "summary fields that differ:\n" << list;
  EXPECT_GT(fa.size(), 50u);
  // The run's figures really are the default job's.
  EXPECT_EQ(fa.at("deadline_misses"), "0");
  EXPECT_EQ(fa.at("complete"), "true");

  // The loaded run's log replays into the controller with no special flags.
  const auto rep = testing::runCommand(testing::cli() + " replay " + loaded.dir + "/holdfast.lcm --into-controller --json", false);
  ASSERT_EQ(rep.exit_code, 0) << rep.output;
  EXPECT_EQ(number(rep.output, "steps_compared"), 3001) << rep.output;
  EXPECT_EQ(number(rep.output, "max_abs_du"), 0) << rep.output;
  EXPECT_EQ(number(rep.output, "law_differences"), 0) << rep.output;
}

// The modelled deadline keeps fallbacks testable in lockstep: a deadline
// below the modelled solve time of the long solves falls back at those steps
// (the solver stops early at some steps, so not at all of them), in sil as
// in sim, and the two agree step for step (no --deadline-ms 0 needed).
TEST(Determinism, AModelledDeadlineMissFallsBackTheSameInSilAndSim) {
  testing::TempDir runs;
  // The default job's solves take 2 to 4 iterations of 45 us on the modelled
  // clock (2 or 3 at all but seven steps of 60 s: realistic_function_tolerance,
  // issue #14): a 0.08 ms deadline is missed by the longer ones, the same
  // steps in every run (measured: 97 of 200 steps).
  const std::string args = "--duration 4 --deadline-ms 0.08";
  const std::string sim_csv = runs.file("sim.csv");
  const auto s = testing::runCommand("HOLDFAST_RUNS_DIR=" + runs.path().string() + " " + testing::cli() +
                                     " sim --no-plot --json --csv " + sim_csv + " " + args, false);
  ASSERT_EQ(s.exit_code, 0) << s.output;
  const SilRun r = testing::sil(runs, args);
  ASSERT_EQ(r.exit_code, 0) << r.report();
  const double misses = number(s.output, "deadline_misses");
  std::printf("modelled deadline 0.08 ms: %.0f of 200 steps missed it, in sim and in sil\n", misses);
  EXPECT_GT(misses, 20) << s.output;
  EXPECT_LT(misses, 200) << s.output;
  EXPECT_EQ(number(r.json, "deadline_misses"), misses) << r.json;
  const Csv a = readCsv(sim_csv), b = readCsv(r.csv);
  ASSERT_EQ(a.rows.size(), 200u);
  ASSERT_EQ(b.rows.size(), a.rows.size());
  for (size_t k = 0; k < a.rows.size(); ++k) {
    for (const char* v : {"status", "law", "x", "y", "z", "psi", "applied_x_port", "applied_z_aft", "iterations"}) {
      ASSERT_EQ(a.rows[k][static_cast<size_t>(a.col(v))], b.rows[k][static_cast<size_t>(b.col(v))]) << v << " at " << k;
    }
  }
}

}  // namespace
}  // namespace holdfast
