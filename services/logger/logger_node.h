#pragma once

#include <string>
#include <vector>

#include "services/common/service.h"

namespace holdfast::service {

struct LoggerNodeOptions {
  CommonOptions common;
  std::string out = "holdfast.lcm";  // the log file (rotations: <stem>.1.lcm, ...)
  double max_mb = 512;               // rotate after this many MiB (0: never)
  int flush_ms = 100;                // at most this much is lost to a crash
  std::string profile_name;          // for the run metadata
  std::string mode;                  // sil, sil-realtime, vehicle, topside
  std::string topics = "all";        // all | link (topside)
  std::vector<std::string> wait_writers;  // READY only once each of these topics has a writer (sil)
};

int runLogger(const LoggerNodeOptions& o);

}  // namespace holdfast::service
