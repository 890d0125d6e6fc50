// sasuv6 (deploy/config/sasuv6.pbtxt: the paper's Tables 3 and 4) built in
// code, for the model's unit tests that read no configuration file.
#pragma once

#include "common/model/allocation.h"
#include "common/model/dynamics.h"

namespace holdfast::testing {

inline model::VehicleParams sasuv6Vehicle() {
  model::VehicleParams p;
  p.inertia << 3.0003, 3.0003, 1.8563, 0.087, 0.087, 0.01553;
  p.linear_drag << 0.7318, 0.7318, 0.3747, 0.001359, 0.001359, 0.006736;
  p.quadratic_drag << 3.006, 3.006, 36.35, 1.2e-5, 1.2e-5, 0.008206;
  p.weight_n = 48.902;
  p.buoyancy_n = 50.406;
  p.cg_m << 0, 0, 0.01115;
  return p;
}

// Six thrusters on arms of 0.211 m, in sasuv6.pbtxt's order and names.
inline model::AllocMatrix sasuv6Allocation() {
  const double l = 0.211;
  return model::allocationFromGeometry({{"x_starboard", {0, l, 0}, {1, 0, 0}},
                                        {"x_port", {0, -l, 0}, {1, 0, 0}},
                                        {"y_bottom", {0, 0, l}, {0, 1, 0}},
                                        {"y_top", {0, 0, -l}, {0, 1, 0}},
                                        {"z_fore", {l, 0, 0}, {0, 0, 1}},
                                        {"z_aft", {-l, 0, 0}, {0, 0, 1}}});
}

}  // namespace holdfast::testing
