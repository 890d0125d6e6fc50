// The lockstep chain's stage times (services/common/stage_times.h, issue #14).
#include "services/common/stage_times.h"

#include <gtest/gtest.h>

#include <string>

namespace holdfast::service {
namespace {

// The number after "key": in the object after `stage`.
double figure(const std::string& json, const std::string& stage, const std::string& key) {
  const size_t at = json.find("\"" + stage + "\"");
  EXPECT_NE(at, std::string::npos) << json;
  const size_t k = json.find("\"" + key + "\":", at);
  EXPECT_NE(k, std::string::npos) << json;
  return std::stod(json.substr(k + key.size() + 3));
}

constexpr long long kStamp = 1'000'000'000'000;  // a state's stamp, ns

TEST(StageTimes, PercentilesAndMeanFromTheStateStamp) {
  StageTimes t({"in", "out"});
  // 100 steps: "in" 1..100 us after the stamp, "out" 1 ms more.
  for (int i = 1; i <= 100; ++i) {
    t.markAt(0, kStamp + i * 1000LL, kStamp);
    t.markAt(1, kStamp + (i + 1000) * 1000LL, kStamp);
  }
  const std::string j = t.json();
  EXPECT_EQ(figure(j, "in", "n"), 100);
  EXPECT_DOUBLE_EQ(figure(j, "in", "mean_us"), 50.5);
  // 5 us bins: the 50th sample (50 us) is in [50, 55), reported at its middle.
  EXPECT_DOUBLE_EQ(figure(j, "in", "p50_us"), 52.5);
  EXPECT_DOUBLE_EQ(figure(j, "in", "p99_us"), 97.5);
  EXPECT_DOUBLE_EQ(figure(j, "out", "mean_us"), 1050.5);
  EXPECT_DOUBLE_EQ(figure(j, "out", "p50_us"), 1052.5);
}

TEST(StageTimes, NoStampOrATimeBeforeItIsNotCountedAndOver100MsIsOutOfTheMean) {
  StageTimes t({"in"});
  t.markAt(0, kStamp + 10'000, 0);            // a timed-out command has no stamp
  t.markAt(0, kStamp - 10'000, kStamp);       // another host's clock
  t.markAt(0, kStamp + 20'000, kStamp);       // 20 us
  t.markAt(0, kStamp + 500'000'000, kStamp);  // 500 ms: a first step's discovery
  t.markAt(3, kStamp + 20'000, kStamp);       // no such stage
  const std::string j = t.json();
  EXPECT_EQ(figure(j, "in", "n"), 2);
  EXPECT_EQ(figure(j, "in", "over_100ms"), 1);
  EXPECT_DOUBLE_EQ(figure(j, "in", "mean_us"), 20.0);
  EXPECT_DOUBLE_EQ(figure(j, "in", "p99_us"), 22.5);
}

TEST(StageTimes, AStageNeverMarkedReportsZeroSamples) {
  const std::string j = StageTimes({"in"}).json();
  EXPECT_EQ(figure(j, "in", "n"), 0);
  EXPECT_EQ(figure(j, "in", "mean_us"), 0);
}

}  // namespace
}  // namespace holdfast::service
