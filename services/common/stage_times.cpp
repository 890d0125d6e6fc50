#include "services/common/stage_times.h"

#include <utility>

#include "common/util/json.h"
#include "services/common/messages.h"

namespace holdfast::service {

StageTimes::StageTimes(std::vector<std::string> stages) {
  for (auto& s : stages) stages_.push_back({std::move(s), std::vector<uint32_t>(kBins, 0), 0, 0, 0.0});
}

void StageTimes::mark(int stage, long long state_stamp_ns) { markAt(stage, steadyNanos(), state_stamp_ns); }

void StageTimes::markAt(int stage, long long at_ns, long long state_stamp_ns) {
  if (stage < 0 || stage >= static_cast<int>(stages_.size()) || state_stamp_ns <= 0 || at_ns < state_stamp_ns) return;
  Stage& s = stages_[static_cast<size_t>(stage)];
  const long long us = (at_ns - state_stamp_ns) / 1000;
  ++s.n;
  if (us >= kBinUs * kBins) {
    ++s.over;
    return;
  }
  ++s.bins[static_cast<size_t>(us / kBinUs)];
  s.sum_us += static_cast<double>(us);
}

namespace {

// The middle of the bin holding the p-th percentile of the samples under 100 ms.
double percentileUs(const std::vector<uint32_t>& bins, long long counted, double p) {
  if (counted <= 0) return 0.0;
  const double want = p / 100.0 * static_cast<double>(counted);
  long long seen = 0;
  for (size_t i = 0; i < bins.size(); ++i) {
    seen += bins[i];
    if (static_cast<double>(seen) >= want && seen > 0) return (static_cast<double>(i) + 0.5) * StageTimes::kBinUs;
  }
  return (static_cast<double>(bins.size()) - 0.5) * StageTimes::kBinUs;
}

}  // namespace

std::string StageTimes::json() const {
  JsonWriter j;
  j.beginObject();
  for (const Stage& s : stages_) {
    const long long counted = s.n - s.over;
    j.key(s.name).beginObject();
    j.field("n", s.n);
    j.field("mean_us", counted > 0 ? s.sum_us / static_cast<double>(counted) : 0.0);
    j.field("p50_us", percentileUs(s.bins, counted, 50)).field("p99_us", percentileUs(s.bins, counted, 99));
    j.field("over_100ms", s.over);
    j.endObject();
  }
  j.endObject();
  return j.str();
}

}  // namespace holdfast::service
