// holdfast-plant: the simulated vehicle. Publishes the state of each sample,
// waits (lockstep) for that sample's actuator command and disturbance, and
// integrates to the next; with --realtime it steps on a 50 Hz monotonic
// timer and uses whatever command has arrived, holding the last one. With
// sensors "realistic" it is also the vehicle's sensors: they sample the
// truth at every internal step and what they deliver is published on the
// sensor topics (docs/navigation.md says why they live here).
#include <spdlog/spdlog.h>

#include "services/common/service.h"
#include "services/plant/plant_node.h"

int main(int argc, char** argv) {
  holdfast::service::installSignalHandlers();
  CLI::App app{"holdfast-plant: the simulated vehicle (6-DOF model, RK4, zero-order hold)"};
  holdfast::service::PlantNode::Options o;
  holdfast::service::addCommonOptions(&app, &o.common);
  app.add_option("--wait-subscribers", o.wait_subscribers, "Readers of the state topic to wait for")->capture_default_str();
  app.add_flag("--start-signal", o.start_signal, "Start stepping on SIGUSR1 (the supervisor's), not at once");
  app.add_option("--inject", o.injections, "Faults KIND@T[+D]; this process applies dvl, fix, depth, imu (repeatable)");
  holdfast::service::parseOrExit(app, argc, argv);
  return holdfast::service::guarded("holdfast-plant", [&] { return holdfast::service::PlantNode(o).run(); });
}
