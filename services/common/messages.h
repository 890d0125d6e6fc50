// Between the generated topic types and the model's types.
#pragma once

#include "common/control/controller.h"
#include "idl/ActuatorCommand.h"
#include "idl/AllocatorStatus.h"
#include "idl/ControllerStatus.h"
#include "idl/Disturbance.h"
#include "idl/Setpoint.h"
#include "idl/ThrustCommand.h"
#include "idl/Event.h"
#include "idl/OperatorCommand.h"
#include "idl/VehicleHealth.h"
#include "idl/VehicleState.h"

namespace holdfast::service {

using model::State;
using model::ThrustVec;
using model::Vec6;

inline State stateOf(const msg::VehicleState& m) {
  State x;
  for (int i = 0; i < 6; ++i) {
    x(i) = m.eta()[static_cast<size_t>(i)];
    x(6 + i) = m.nu()[static_cast<size_t>(i)];
  }
  return x;
}

template <size_t N>
Vec6 vec6(const std::array<double, N>& a) {
  Vec6 v;
  for (int i = 0; i < 6; ++i) v(i) = a[static_cast<size_t>(i)];
  return v;
}

template <size_t N>
void put(std::array<double, N>& a, const Vec6& v) {
  for (int i = 0; i < 6; ++i) a[static_cast<size_t>(i)] = v(i);
}

inline ThrustVec thrustOf(const std::array<double, 16>& a, int n) {
  ThrustVec u(n);
  for (int i = 0; i < n; ++i) u(i) = a[static_cast<size_t>(i)];
  return u;
}

inline void putThrust(std::array<double, 16>& a, const ThrustVec& u) {
  a.fill(0.0);
  for (Eigen::Index i = 0; i < u.size() && i < 16; ++i) a[static_cast<size_t>(i)] = u(i);
}

inline unsigned char code(control::ActiveLaw l) { return static_cast<unsigned char>(l); }
inline unsigned char code(control::StepStatus s) { return static_cast<unsigned char>(s); }
inline unsigned char code(control::ControllerKind k) { return static_cast<unsigned char>(k); }

long long wallNanos();      // system clock, ns since the epoch (for ages across hosts)
long long steadyNanos();    // steady clock, ns (latency within a host)

}  // namespace holdfast::service
