// holdfast-station: the topside's one long-lived DDS participant (issue #13).
// It records the link (the topside log), sends the operator heartbeat, and
// serves the web console (http://127.0.0.1:8080/) and the Foxglove bridge
// (ws://127.0.0.1:8765). `holdfast setpoint`, `arm`, `disarm`, `estop`,
// `reset` and `monitor` go through it when it runs.
#include "services/common/service.h"
#include "services/station/station_node.h"

int main(int argc, char** argv) {
  holdfast::service::installSignalHandlers();
  CLI::App app{"holdfast-station: the topside operator station (web console, Foxglove bridge, topside log)"};
  holdfast::station::StationOptions o;
  o.common.config_file = holdfast::service::sourcePath("deploy/config/sasuv6.pbtxt");
  app.add_option("--config", o.common.config_file, "Configuration (operations {}: setpoint box, link timeout)")->capture_default_str();
  holdfast::service::addDdsOptions(&app, &o.common);
  app.add_option("--listen", o.listen, "The console's HTTP address, ADDR:PORT (non-loopback needs --token-file)")->capture_default_str();
  app.add_option("--foxglove", o.foxglove, "The Foxglove WebSocket bridge, ADDR:PORT, or off")->capture_default_str();
  app.add_option("--token-file", o.token_file, "Read the session token from this file (first line, >= 16 characters) "
                 "instead of making one");
  app.add_option("--out", o.out, "The topside log (default runs/station-<UTC>/topside.lcm; off: none)");
  app.add_option("--max-mb", o.max_mb, "Start a new log file after this many MiB (0: never)")->check(CLI::Range(0.0, 1e6))->capture_default_str();
  app.add_option("--assets", o.assets_dir, "The console's page and scripts (default: services/station/web of the source tree; installed: share/holdfast/web)");
  app.add_option("--heartbeat-hz", o.heartbeat_hz, "Operator heartbeat rate")->check(CLI::Range(0.5, 50.0))->capture_default_str();
  bool no_heartbeat = false;
  app.add_flag("--no-heartbeat", no_heartbeat, "Send no operator heartbeat: a station that only watches (the vehicle's "
               "link failsafe then ignores this topside)");
  app.add_option("--duration", o.duration_s, "Stop after this many seconds (0: until SIGINT / SIGTERM)")->check(CLI::Range(0.0, 1e7));
  app.add_option("--run-id", o.common.run_id, "Run id of the topside log");
  holdfast::service::parseOrExit(app, argc, argv);
  if (no_heartbeat) o.heartbeat_hz = 0.0;
  return holdfast::service::guarded("holdfast-station", [&] { return holdfast::station::runStation(o); });
}
