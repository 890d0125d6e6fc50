// The lockstep QoS profiles (deploy/dds/qos.xml) on real Fast DDS
// participants in this process: a reader whose match completes after a
// sample was written still receives it (issue #10: with volatile readers a
// lockstep run stalled at step 0 when the controller published its first
// command before its side of the match with the allocator was complete).
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "common/transport/domain.h"
#include "common/transport/transport.h"
#include "idl/ThrustCommand.h"
#include "tests/support/process.h"

namespace holdfast::transport {
namespace {

TEST(LockstepQos, AReaderThatMatchesAfterTheWriteStillGetsTheSample) {
  const DomainLock lock = DomainLock::reserve(-1);
  ASSERT_TRUE(lock.held());
  ParticipantOptions po;
  po.domain = lock.domain();
  po.profiles_file = testing::sourcePath("deploy/dds/sil.xml");
  po.log_warnings = false;
  po.name = "test-writer";
  Participant a(po);
  auto w = a.writer<msg::ThrustCommand>(topic::kThrustCommand, "lockstep");
  msg::ThrustCommand c;
  c.step(0);
  c.thruster_count(6);
  ASSERT_TRUE(w->write(c));  // nobody is listening yet
  po.name = "test-reader";
  Participant b(po);
  Notifier n;
  auto r = b.reader<msg::ThrustCommand>(topic::kThrustCommand, "lockstep", &n, Ordering::kStrictStep);
  msg::ThrustCommand got;
  bool have = false;
  for (int i = 0; i < 200 && !have; ++i) {  // up to 10 s for discovery
    n.waitUntil(std::chrono::steady_clock::now() + std::chrono::milliseconds(50));
    have = r->take(&got);
  }
  ASSERT_TRUE(have) << "the step-0 command written before the match never arrived";
  EXPECT_EQ(got.step(), 0);
}

}  // namespace
}  // namespace holdfast::transport
