// The filter on Fast DDS's own log (common/transport/fastdds_log.h): it drops
// the shared-memory transport's first-send warning once per transport and
// nothing else.
#include <gtest/gtest.h>

#include "common/transport/fastdds_log.h"

namespace holdfast::transport {
namespace {

TEST(FastDdsLogFilter, DropsOneFirstSendWarningPerSharedMemoryTransportAndNoMore) {
  FastDdsLogFilter f;
  const std::string w = FastDdsLogFilter::kShmFirstSend;
  EXPECT_FALSE(f.suppress(w)) << "no transport yet: a real shortage is printed";
  f.expectShmTransport();
  f.expectShmTransport();
  EXPECT_FALSE(f.suppress("Some other warning")) << "only the one message";
  EXPECT_FALSE(f.suppress(w + " (more)")) << "only the exact message";
  EXPECT_TRUE(f.suppress(w));
  EXPECT_TRUE(f.suppress(w));
  EXPECT_FALSE(f.suppress(w)) << "a third one, with two transports, is a real shortage";
  EXPECT_EQ(f.suppressed(), 2);
}

}  // namespace
}  // namespace holdfast::transport
