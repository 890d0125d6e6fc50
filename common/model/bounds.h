// Physical limits on how fast any controller can move the vehicle: the
// minimum-time figures of `holdfast config check` (paper-notes "Checks").
#pragma once

namespace holdfast::model {

// One axis: m x_ddot = F + f - d1 x_dot - d2 x_dot |x_dot|, |F| <= force,
// with a constant external force f (net buoyancy, a current) that assists the
// motion when `assist` > 0 and opposes it when < 0.
struct Axis1D {
  double force = 0.0;           // N or N m
  double mass = 1.0;            // kg or kg m^2
  double linear_drag = 0.0;     // kg/s
  double quadratic_drag = 0.0;  // kg/m
  double assist = 0.0;          // N or N m, along the direction of travel
};

// Minimum time to travel `distance` from rest to rest: bang-bang with one
// switch (full force, then full reverse force; drag helps the braking).
// Returns +inf when the vehicle cannot start (force + assist <= 0) or stop
// (force - assist <= 0).
double minTimeRestToRest(double distance, const Axis1D& axis);

}  // namespace holdfast::model
