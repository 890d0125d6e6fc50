// Where a running station says it is (issue #13): one small JSON file per
// DDS domain, mode 0600, in a directory only this user can read:
//   $HOLDFAST_STATION_DIR, else $XDG_RUNTIME_DIR/holdfast, else /tmp/holdfast-<uid>
// It holds the station's pid, the console's URL and the session token, so
// that `holdfast setpoint` and the other tools on this computer can go
// through the station instead of starting a DDS participant of their own.
#pragma once

#include <optional>
#include <string>

namespace holdfast::station {

struct StationInfo {
  long long pid = 0;
  std::string host;  // the console's address, as a client dials it
  int port = 0;
  std::string token;
  int domain = 0;
};

std::string stationFile(int domain);
// Writes it (0600, atomically); throws std::runtime_error naming the file.
void writeStationFile(const StationInfo& s);
void removeStationFile(int domain, long long pid);
// The station of this domain, when its file exists and its process lives.
std::optional<StationInfo> findStation(int domain);

}  // namespace holdfast::station
