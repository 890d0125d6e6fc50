// holdfast_test_inject: publishes bad navigation_state samples (what the
// controller acts on) on a domain, as a faulty or hostile participant
// would: NaN fields, a step from the past, a step far in the future. For
// the SIL fault tests only.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <thread>

#include "common/transport/transport.h"
#include "idl/NavigationState.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: holdfast_test_inject DOMAIN PROFILE_XML COUNT\n");
    return 2;
  }
  holdfast::transport::ParticipantOptions po;
  po.domain = std::atoi(argv[1]);
  po.name = "holdfast-test-inject";
  po.profiles_file = argv[2];
  holdfast::transport::Participant p(po);
  auto w = p.writer<holdfast::msg::NavigationState>(holdfast::transport::topic::kNavigationState, "lockstep");
  // Every reader of the estimate (controller, allocator, logger and the
  // supervisor's recorder) matched, and a moment for the other side of each
  // match: a best-effort reader drops what arrives before it matched.
  for (int i = 0; i < 250 && w.get() != nullptr && w->matchedReaders() < 4; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const int count = std::atoi(argv[3]);
  for (int i = 0; i < count; ++i) {
    holdfast::msg::NavigationState nan;
    nan.step(1000000 + i);
    nan.eta()[2] = std::numeric_limits<double>::quiet_NaN();
    w->write(nan);
    holdfast::msg::NavigationState past;
    past.step(1);
    past.eta()[0] = 100.0;  // a wild state that must not be acted on
    w->write(past);
    holdfast::msg::NavigationState future;
    future.step(100000000);
    future.eta()[0] = -100.0;
    w->write(future);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::printf("injected %d x 3 samples, %d readers matched\n", count, w->matchedReaders());
  return 0;
}
