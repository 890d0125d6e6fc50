#pragma once

#include "services/common/service.h"

namespace holdfast::service {
int runDisturbance(const CommonOptions& o);
}
