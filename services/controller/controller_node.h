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
  // Started again after it died (holdfast sil --restart adds --restarted).
  // Lockstep: only then is the allocator's last status waited for; at a
  // first start it has none (it answers commands only), and the wait was
  // half a second of every run (issue #14). Real time always waits.
  bool restarted = false;
};

int runController(const ControllerNodeOptions& o);

}  // namespace holdfast::service
