#pragma once

#include <string>
#include <vector>

#include "common/model/plant.h"
#include "services/common/messages.h"
#include "services/common/service.h"

namespace holdfast::service {

class PlantNode {
 public:
  struct Options {
    CommonOptions common;
    int wait_subscribers = 1;
    bool start_signal = false;
    std::vector<std::string> injections;  // --inject: the sensor kinds are this process's

  };
  explicit PlantNode(Options o) : o_(std::move(o)) {}
  int run();

 private:
  Options o_;
};

}  // namespace holdfast::service
