// holdfast-station (issue #13): the one topside DDS participant. It records
// what crosses the link (the topside log), sends the operator heartbeat and
// the operator's commands, and serves the web console and the Foxglove
// bridge (web_server.h).
#pragma once

#include <string>

#include "services/common/service.h"

namespace holdfast::station {

struct StationOptions {
  service::CommonOptions common;
  std::string listen = "127.0.0.1:8080";
  std::string foxglove = "127.0.0.1:8765";  // "off": no bridge
  std::string token_file;
  std::string out;       // the topside log ("": runs/station-<UTC>/topside.lcm; "off": none)
  double max_mb = 512.0;
  std::string assets_dir;  // "": the console's assets in the source tree
  double heartbeat_hz = 2.0;
  double duration_s = 0.0;  // 0: until SIGINT / SIGTERM
};

int runStation(const StationOptions& o);

// ADDR:PORT (IPv4 or [IPv6]); false and a reason naming the flag and value.
bool parseEndpoint(const std::string& flag, const std::string& text, std::string* address, int* port, std::string* why);
bool isLoopback(const std::string& address);

}  // namespace holdfast::station
