// An operator command for the mode machine's unit tests.
#pragma once

#include <cstdint>
#include <string>

#include "common/ops/vehicle_mode.h"

namespace holdfast::ops {

inline Command cmd(CommandKind k, uint64_t seq, const std::string& src = "holdfast-operator", uint64_t epoch = 1) {
  Command c;
  c.kind = k;
  c.source = src;
  c.epoch = epoch;
  c.sequence = seq;
  return c;
}

}  // namespace holdfast::ops
