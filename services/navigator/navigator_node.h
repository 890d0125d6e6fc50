#pragma once

#include "services/common/service.h"

namespace holdfast::service {

struct NavigatorNodeOptions {
  CommonOptions common;
};

int runNavigator(const NavigatorNodeOptions& o);

}  // namespace holdfast::service
