// Closed-loop runs from the shipped profiles, for tests.
#pragma once

#include <string>

#include "common/config/overrides.h"
#include "common/sim/closed_loop.h"
#include "tests/support/process.h"

namespace holdfast::testing {

inline sim::RunSetup setupFor(const config::RunOverrides& o, const std::string& profile = "sasuv6") {
  const config::LoadedConfig lc =
      config::loadForRun(sourcePath("deploy/config/" + profile + ".pbtxt"), "", o);
  return sim::makeRunSetup(lc.merged);
}

inline config::RunOverrides overrides(const std::string& controller, const std::string& initial, double duration,
                                      double deadline_ms = 0.0) {
  config::RunOverrides o;
  o.controller = controller;
  o.initial = initial;
  o.duration_s = duration;
  o.deadline_ms = deadline_ms;  // 0: wait for the solver, so results do not depend on timing
  // The control laws' own tests: the true state and thrust as commanded
  // (navigation and thrusters have theirs: tests/nav, tests/sim).
  o.sensors = "ideal";
  o.thrusters = "ideal";
  return o;
}

}  // namespace holdfast::testing
