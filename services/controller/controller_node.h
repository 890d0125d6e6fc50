#pragma once

#include "services/common/service.h"

namespace holdfast::service {

struct ControllerNodeOptions {
  CommonOptions common;
};

int runController(const ControllerNodeOptions& o);

}  // namespace holdfast::service
