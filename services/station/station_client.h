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

// A top-level field of a JSON object as text: a string as is, a number as
// %.10g, a bool as true/false; "" when absent or not JSON. For the
// station's replies and its station file.
std::string jsonField(const std::string& json, const std::string& key);

// METHOD TARGET on host:port, "Authorization: Bearer TOKEN", a JSON body;
// gives up after timeout_s.
HttpResult httpRequest(const std::string& host, int port, const std::string& method, const std::string& target,
                       const std::string& token, const std::string& body, double timeout_s);

}  // namespace holdfast::station
