// What Holdfast lets through of Fast DDS's own log (common/transport/transport.cpp
// routes it to stderr). One message is dropped, and only as often as it is
// known to be harmless:
//
// Fast DDS 2.9.1 prints "Buffer is being invalidated, segment_size may be
// insufficient" once for every shared-memory transport, at its first send,
// whatever the segment's size. SharedMemTransport::init() allocates the whole
// segment as one buffer to zero it (forcing the pages in) and releases the
// handle; the buffer stays on the segment's allocated list with no free bytes
// left, so the first allocation for a message recovers it through
// invalidate_if_not_processing(), which logs the warning unconditionally
// (eprosima/Fast-DDS#6206 reports it as spurious). Measured here: every
// service of `holdfast sil` printed it once, when its first peer was
// discovered, with segments of 1, 32 and 256 MiB and port queues of 8,192 and
// 65,536 alike; a process alone printed nothing (docs/sil.md).
//
// The filter drops one such message per shared-memory transport created in
// the process; every further one (a segment really too small for what is in
// flight) is printed.
#pragma once

#include <atomic>
#include <string>

namespace holdfast::transport {

class FastDdsLogFilter {
 public:
  static constexpr const char* kShmFirstSend = "Buffer is being invalidated, segment_size may be insufficient";
  // A participant with a shared-memory transport is about to be created.
  void expectShmTransport() { benign_.fetch_add(1); }
  // True: drop this message (one of the expected first-send warnings).
  bool suppress(const std::string& message);
  int suppressed() const { return suppressed_.load(); }

 private:
  std::atomic<int> benign_{0};
  std::atomic<int> suppressed_{0};
};

// The process's filter, the one the Fast DDS log consumer asks.
FastDdsLogFilter& fastDdsLogFilter();

}  // namespace holdfast::transport
