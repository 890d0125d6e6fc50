// Physical limits on how fast any controller can move the vehicle: the
// minimum-time figures of `holdfast config check` (paper-notes "Checks").
#pragma once

namespace holdfast::model {

// One axis: m x_ddot = F - d1 x_dot - d2 x_dot |x_dot|, |F| <= force.
struct Axis1D {
  double force = 0.0;           // N or N m
  double mass = 1.0;            // kg or kg m^2
  double linear_drag = 0.0;     // kg/s
  double quadratic_drag = 0.0;  // kg/m
};

// Minimum time to travel `distance` from rest to rest: bang-bang with one
// switch (full force, then full reverse force; drag helps the braking).
// Returns +inf when force <= 0 and distance > 0.
double minTimeRestToRest(double distance, const Axis1D& axis);

}  // namespace holdfast::model
