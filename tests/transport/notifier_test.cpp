// The notifier a service's loop sleeps on (common/transport): with data
// wake-ups off (the logger, issue #14) a sample is still recorded as pending
// for the next drain, and a match or liveliness change still wakes the loop.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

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

// Inline (issue #14): the navigator and the allocator run their step on the
// receive thread that delivered the sample. No sample may be left behind
// because another thread was running the body, and two runs never overlap.
TEST(Notifier, InlineBodiesNeverOverlapAndLeaveNoSampleBehind) {
  Notifier n;
  std::mutex qm;
  std::deque<int> queue;  // a reader's queue
  std::atomic<int> running{0}, overlaps{0};
  long long taken = 0;    // only touched by the body
  n.setInline([&] {
    if (running.fetch_add(1) != 0) ++overlaps;
    for (;;) {
      std::lock_guard<std::mutex> l(qm);
      if (queue.empty()) break;
      queue.pop_front();
      ++taken;
    }
    std::this_thread::yield();
    running.fetch_sub(1);
  });
  constexpr int kThreads = 4, kEach = 5000;
  std::vector<std::thread> receivers;
  for (int t = 0; t < kThreads; ++t) {
    receivers.emplace_back([&] {
      for (int i = 0; i < kEach; ++i) {
        {
          std::lock_guard<std::mutex> l(qm);
          queue.push_back(i);
        }
        n.notifyData();  // what a reader's on_data_available calls
      }
    });
  }
  for (auto& r : receivers) r.join();
  n.setInline({});
  EXPECT_EQ(overlaps.load(), 0);
  EXPECT_EQ(taken, static_cast<long long>(kThreads) * kEach) << "samples left in the queue: " << queue.size();
}

TEST(Notifier, WhatAnInlineBodyThrowsOnAReceiveThreadIsRethrownInTheLoop) {
  Notifier n;
  int runs = 0;
  n.setInline([&] {
    ++runs;
    throw std::runtime_error("the filter diverged");
  });
  std::thread receiver([&] { n.notifyData(); });
  receiver.join();
  EXPECT_EQ(runs, 1);
  try {
    n.runInlineFromLoop();
    ADD_FAILURE() << "nothing rethrown";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "the filter diverged");
  }
  n.notifyData();
  EXPECT_EQ(runs, 1) << "a failed body runs no more";
  n.setInline({});
}

TEST(Notifier, TurningInlineOffWaitsForARunningBody) {
  Notifier n;
  std::atomic<bool> started{false}, finished{false};
  n.setInline([&] {
    started = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    finished = true;
  });
  std::thread receiver([&] { n.notifyData(); });
  while (!started) std::this_thread::yield();
  n.setInline({});
  EXPECT_TRUE(finished.load()) << "off while the body still ran: its state could already be gone";
  receiver.join();
  n.notifyData();  // off: the loop is woken, no body runs
  EXPECT_TRUE(n.waitUntil(Clock::now()));
}

}  // namespace
}  // namespace holdfast::transport
