#include "common/transport/fastdds_log.h"

namespace holdfast::transport {

bool FastDdsLogFilter::suppress(const std::string& message) {
  if (message != kShmFirstSend) return false;
  int left = benign_.load();
  while (left > 0) {
    if (benign_.compare_exchange_weak(left, left - 1)) {
      suppressed_.fetch_add(1);
      return true;
    }
  }
  return false;
}

FastDdsLogFilter& fastDdsLogFilter() {
  static FastDdsLogFilter filter;
  return filter;
}

}  // namespace holdfast::transport
