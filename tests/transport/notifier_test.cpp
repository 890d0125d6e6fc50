// The notifier a service's loop sleeps on (common/transport): with data
// wake-ups off (the logger, issue #14) a sample is still recorded as pending
// for the next drain, and a match or liveliness change still wakes the loop.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "common/transport/transport.h"

namespace holdfast::transport {
namespace {

using Clock = std::chrono::steady_clock;

TEST(Notifier, ASampleWithDataWakeupsOffIsStillPendingForTheNextDrain) {
  Notifier n;
  n.setDataWakeups(false);
  n.notifyData();
  EXPECT_TRUE(n.waitUntil(Clock::now())) << "the sample's notification was lost";
  EXPECT_FALSE(n.waitUntil(Clock::now())) << "one notification, taken once";
}

TEST(Notifier, AMatchStillWakesALoopWhoseDataWakeupsAreOff) {
  Notifier n;
  n.setDataWakeups(false);
  std::thread matcher([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    n.notify();  // what a reader's on_subscription_matched calls
  });
  // A wake that never came would hold the loop for its whole minute.
  const auto t0 = Clock::now();
  EXPECT_TRUE(n.waitUntil(t0 + std::chrono::seconds(60)));
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(30));
  matcher.join();
}

TEST(Notifier, DataWakeupsAreOnUnlessTurnedOff) {
  Notifier n;
  std::thread reader([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    n.notifyData();
  });
  const auto t0 = Clock::now();
  EXPECT_TRUE(n.waitUntil(t0 + std::chrono::seconds(60)));
  EXPECT_LT(Clock::now() - t0, std::chrono::seconds(30));
  reader.join();
}

}  // namespace
}  // namespace holdfast::transport
