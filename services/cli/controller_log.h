// What `holdfast replay --into-controller` keeps of a log: per step, the
// controller's inputs and what it answered, and nothing else of the seven
// messages they came in (issue #14). As whole messages the default job's
// log takes about 4.7 kB a step (the seven types' sizes, their vectors and
// map nodes; a navigation state alone is 1,584 bytes, 1,152 of them its
// covariance), here about 1.7 kB: the replay's peak RSS on its 60 s log
// went from 30.4 MB to 21.1 MB, and a one-hour log no longer needs about
// 850 MB. New memory is dear on the VM the project is measured on
// (docs/telemetry.md).
#pragma once

#include <array>
#include <map>
#include <vector>

#include "common/model/types.h"
#include "services/common/messages.h"
#include "services/common/nav_messages.h"
#include "services/common/step_assembler.h"

namespace holdfast::cli {

struct ControllerLog {
  // A state the controller was given: the navigator's estimate (issue #11),
  // or the plant's state in logs from before it.
  struct Pose {
    model::State x;
    double t = 0.0;      // sim_time_s
    bool valid = true;   // the estimate is initialised
  };
  struct Command {
    std::array<double, 16> thrust{};
    int law = 0, status = 0;
  };
  struct Status {
    int status = 0, iterations = 0;
    std::array<double, 6> integral{}, disturbance_estimate{}, eta_d{};
    std::vector<double> warm_start, reference_preview;
  };

  // Keyed by step; a step recorded twice keeps the later sample, as
  // service::StepAssembler does.
  std::map<long long, Pose> states;      // the plant's (vehicle_state)
  std::map<long long, Pose> navigation;  // the navigator's (navigation_state)
  std::map<long long, Command> commands;
  std::map<long long, std::array<double, 16>> actuators;  // the thrust applied
  std::map<long long, std::array<bool, 16>> healths;      // the allocator's healthy thrusters
  std::map<long long, Status> statuses;
  std::map<long long, std::array<double, 6>> disturbances;  // tau_e, inertial

  void add(const msg::VehicleState& m);
  void add(const msg::NavigationState& m);
  void add(const msg::ThrustCommand& m);
  void add(const msg::ActuatorCommand& m);
  void add(const msg::AllocatorStatus& m);
  void add(const msg::ControllerStatus& m);
  void add(const msg::Disturbance& m);

  // The same from whole messages (replay --into-navigator reads them all).
  static ControllerLog of(const service::StepAssembler& steps);
};

}  // namespace holdfast::cli
