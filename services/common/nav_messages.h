// Between the navigation types (common/nav) and their topics (issue #11):
// the simulated sensors' samples, the lockstep sync marker and the estimate.
#pragma once

#include "common/nav/eskf.h"
#include "common/nav/sensors.h"
#include "idl/Attitude.h"
#include "idl/Depth.h"
#include "idl/Dvl.h"
#include "idl/Imu.h"
#include "idl/NavigationState.h"
#include "idl/PositionFix.h"
#include "idl/SensorSync.h"
#include "services/common/messages.h"

namespace holdfast::service {

// One control step's deliveries as messages (delivered at `step`, time t).
struct SensorMessages {
  std::vector<msg::Imu> imu;
  std::vector<msg::Attitude> attitude;
  std::vector<msg::Depth> depth;
  std::vector<msg::Dvl> dvl;
  std::vector<msg::PositionFix> fix;
  msg::SensorSync sync;
};
SensorMessages toMessages(const nav::SensorFrame& f, long long step, double t);

// Messages back into a frame, in the order given (the filter sorts).
void addToFrame(const msg::Imu& m, nav::SensorFrame* f);
void addToFrame(const msg::Attitude& m, nav::SensorFrame* f);
void addToFrame(const msg::Depth& m, nav::SensorFrame* f);
void addToFrame(const msg::Dvl& m, nav::SensorFrame* f);
void addToFrame(const msg::PositionFix& m, nav::SensorFrame* f);

msg::NavigationState toMessage(const nav::NavEstimate& e, long long step);
// The truth passed through (sensors "ideal").
msg::NavigationState truthMessage(const msg::VehicleState& s);
State stateOf(const msg::NavigationState& m);
nav::Cov12 covarianceOf(const msg::NavigationState& m);

}  // namespace holdfast::service
