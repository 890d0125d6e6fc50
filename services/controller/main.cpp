// holdfast-controller: the PD / PID / MPC / LMPC / LBMPC controller with its
// deadline watchdog (common/control), wired to DDS: state, setpoint,
// disturbance (feedforward "truth"), applied thrust and thruster health in;
// thrust command and status out.
#include "services/common/service.h"
#include "services/controller/controller_node.h"

int main(int argc, char** argv) {
  holdfast::service::installSignalHandlers();
  CLI::App app{"holdfast-controller: LBMPC (or PD, PID, MPC, LMPC) with a PID fallback"};
  holdfast::service::ControllerNodeOptions o;
  holdfast::service::addCommonOptions(&app, &o.common);
  app.add_option("--inject", o.injections,
                 "Faults KIND@T[+D]; this service applies link and estop in lockstep and publishes every one's event "
                 "(repeatable)");
  app.add_flag("--restarted", o.restarted,
               "Started again after it died: in lockstep, first wait (500 ms at most) for the allocator's last status, "
               "to resume its mode (holdfast sil --restart adds it)");
  holdfast::service::parseOrExit(app, argc, argv);
  return holdfast::service::guarded("holdfast-controller", [&] { return holdfast::service::runController(o); });
}
