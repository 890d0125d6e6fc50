// holdfast-allocator: actuator safety between the controller and the
// thrusters: limits, slew rate, bounded allocation of wrenches, a health mask,
// and zero thrust when no fresh command arrived within the timeout.
#include "services/allocator/allocator_node.h"
#include "services/common/service.h"

int main(int argc, char** argv) {
  holdfast::service::installSignalHandlers();
  CLI::App app{"holdfast-allocator: thrust or wrench in, actuator command out"};
  holdfast::service::AllocatorNodeOptions o;
  holdfast::service::addCommonOptions(&app, &o.common);
  app.add_option("--fail-thruster", o.failures, "Kill thruster I at simulated time T s: I@T (repeatable)");
  app.add_option("--inject", o.injections, "Faults KIND@T[+D]; this service applies thruster:I (repeatable)");
  app.add_option("--timeout", o.timeout_s, "Zero thrust after this long without a fresh command (default: the config's)");
  holdfast::service::parseOrExit(app, argc, argv);
  return holdfast::service::guarded("holdfast-allocator", [&] { return holdfast::service::runAllocator(o); });
}
