// Thrusters as an ESC drives them (issue #11; docs/navigation.md,
// "Thrusters"): an ESC command in microseconds, a thrust curve (µs -> N
// along the thruster's direction, with the deadband around neutral),
// asymmetric limits (reverse about 78 % of forward, as for a Blue Robotics
// T200), a first-order response, and a direction flag that mirrors the
// command about neutral (ArduSub's MOTn_DIRECTION, for a motor wired or a
// propeller fitted the other way). Pure: no clocks, no I/O.
#pragma once

#include <string>
#include <vector>

#include "common/model/types.h"

namespace holdfast::model {

struct ThrusterCurve {
  std::vector<double> esc_us;    // strictly increasing
  std::vector<double> thrust_n;  // non-decreasing, 0 over the deadband around neutral
};

struct ThrusterSpec {
  ThrusterCurve curve;           // for direction +1
  double esc_min_us = 1100.0;
  double esc_neutral_us = 1500.0;
  double esc_max_us = 1900.0;
  double time_constant_s = 0.15;  // first-order response of the thrust to a new command
  int direction = 1;              // +1, or -1: the ESC command is mirrored about neutral

  // Steady-state thrust (N, along the thruster's direction) for a command.
  double thrustFromEsc(double esc_us) const;
  // The command whose steady-state thrust is `thrust_n`, clamped to the
  // limits: neutral for 0; otherwise on the branch beyond the deadband, so
  // a small thrust is not lost in it (deadband compensation).
  double escForThrust(double thrust_n) const;
  double maxForwardN() const;    // >= 0
  double maxReverseN() const;    // <= 0
  // Why the spec cannot be used, or empty.
  std::string problem() const;
};

// The thrusters of a vehicle with their lagged thrust (the plant's state).
class ThrusterBank {
 public:
  ThrusterBank() = default;
  explicit ThrusterBank(std::vector<ThrusterSpec> specs);
  int size() const { return static_cast<int>(specs_.size()); }
  const std::vector<ThrusterSpec>& specs() const { return specs_; }
  // The thrust each thruster gives now (N).
  const ThrustVec& thrust() const { return thrust_; }
  // Advances the thrust over `h` seconds toward the steady-state thrust of
  // `esc_us` (exact for a command held over h).
  void advance(double h, const ThrustVec& esc_us);
  void reset() { thrust_.setZero(size()); }

 private:
  std::vector<ThrusterSpec> specs_;
  ThrustVec thrust_;
};

}  // namespace holdfast::model
