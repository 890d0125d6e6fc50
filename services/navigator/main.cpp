// holdfast-navigator: the navigation filter (common/nav/eskf.h) wired to
// DDS. Sensors "realistic": the IMU, attitude, depth, DVL and fix topics in,
// one estimate per control step out on rt/holdfast/navigation_state
// (lockstep: once the plant's sensor_sync says every sample of the step has
// arrived). Sensors "ideal": the plant's true state passed through.
#include "services/navigator/navigator_node.h"

int main(int argc, char** argv) {
  holdfast::service::installSignalHandlers();
  CLI::App app{"holdfast-navigator: the error-state EKF between the sensors and the controller"};
  holdfast::service::NavigatorNodeOptions o;
  holdfast::service::addCommonOptions(&app, &o.common);
  holdfast::service::parseOrExit(app, argc, argv);
  return holdfast::service::guarded("holdfast-navigator", [&] { return holdfast::service::runNavigator(o); });
}
