// Where a lockstep step's time goes (issue #14): each service on the control
// chain marks its stages of a step (its trigger arrived, its loop woke, its
// output written, ...) as microseconds since the plant stamped that step's
// state (VehicleState.stamp_ns, echoed down the chain as state_stamp_ns).
// The stamps are this host's steady clock, so the figures mean something only
// with the whole chain on one computer (sil). `tools/holdfast bench sil` reads
// them from the services' STATS and sets them beside the bare bus's hops.
//
// A measurement only: nothing reads it back, so it cannot change a command.
// Fixed memory (a histogram of 5 us bins up to 100 ms per stage), so a
// vehicle running for days does not grow it.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace holdfast::service {

class StageTimes {
 public:
  static constexpr long long kBinUs = 5;
  static constexpr int kBins = 20000;  // 100 ms

  explicit StageTimes(std::vector<std::string> stages);
  // Stage `stage` of the step whose state was stamped `state_stamp_ns`
  // happened now (or at `at_ns`). A stamp of 0 (a timed-out command has
  // none) or a time before it is not counted.
  void mark(int stage, long long state_stamp_ns);
  void markAt(int stage, long long at_ns, long long state_stamp_ns);
  // At a time the transport gave (Reader::take's arrival).
  void markAt(int stage, std::chrono::steady_clock::time_point at, long long state_stamp_ns) {
    markAt(stage, std::chrono::duration_cast<std::chrono::nanoseconds>(at.time_since_epoch()).count(), state_stamp_ns);
  }
  // {"<stage>": {"n": .., "mean_us": .., "p50_us": .., "p99_us": .., "over_100ms": ..}, ...}
  // The mean is over the samples under 100 ms (a first step's discovery
  // would otherwise dominate it); "over_100ms" counts the rest.
  std::string json() const;

 private:
  struct Stage {
    std::string name;
    std::vector<uint32_t> bins;
    long long n = 0, over = 0;
    double sum_us = 0.0;
  };
  std::vector<Stage> stages_;
};

}  // namespace holdfast::service
