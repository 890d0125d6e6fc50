#pragma once

#include "services/common/service.h"

namespace holdfast::service {

struct LoggerNodeOptions {
  CommonOptions common;
};

int runLogger(const LoggerNodeOptions& o);

}  // namespace holdfast::service
