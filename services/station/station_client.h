// A local tool's way to the running station (issue #13): one HTTP request
// to its console, with the session token of the station file.
#pragma once

#include <string>

namespace holdfast::station {

struct HttpResult {
  int status = 0;     // 0: no answer (error says why)
  std::string body;
  std::string error;
};

// METHOD TARGET on host:port, "Authorization: Bearer TOKEN", a JSON body;
// gives up after timeout_s.
HttpResult httpRequest(const std::string& host, int port, const std::string& method, const std::string& target,
                       const std::string& token, const std::string& body, double timeout_s);

}  // namespace holdfast::station
