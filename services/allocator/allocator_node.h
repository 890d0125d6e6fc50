#pragma once

#include <string>
#include <vector>

#include "services/common/service.h"

namespace holdfast::service {

struct AllocatorNodeOptions {
  CommonOptions common;
  std::vector<std::string> failures;  // "I@T"
  std::vector<std::string> injections;  // --inject thruster:I@T[+D] (other kinds are the plant's)
  double timeout_s = 0.0;             // 0: actuation.command_timeout_s
};

int runAllocator(const AllocatorNodeOptions& o);

}  // namespace holdfast::service
