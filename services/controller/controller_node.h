#pragma once

#include <string>
#include <vector>

#include "services/common/service.h"

namespace holdfast::service {

struct ControllerNodeOptions {
  CommonOptions common;
  // Lockstep: the simulated operator's faults (link, estop) and the inject
  // events (sim/operator.h); real time: only the events.
  std::vector<std::string> injections;
};

int runController(const ControllerNodeOptions& o);

}  // namespace holdfast::service
