#pragma once

#include "services/common/service.h"

namespace holdfast::service {

struct ControllerNodeOptions {
  CommonOptions common;
  double input_timeout_s = 0.5;
};

int runController(const ControllerNodeOptions& o);

}  // namespace holdfast::service
