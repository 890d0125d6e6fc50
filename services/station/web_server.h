// The station's two servers (issue #13), on one Boost.Asio thread:
//   console   HTTP + WebSocket: the page and its assets, the JSON API under
//             /api/ (token first, commands by POST only), the live view on /ws
//   foxglove  WebSocket, subprotocol foxglove.websocket.v1: every topic the
//             station records, Protobuf-encoded, schema from the telemetry
//             FileDescriptorSet
// Boost.Beast, from Debian's libboost-dev: header-only, already the Boost
// the toolchain carries, HTTP and WebSocket in one library with the same
// asynchronous model, and no second event loop to own (libwebsockets would
// bring its own loop and C callbacks).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace holdfast::station {

struct HttpReply {
  int status = 200;
  std::string body;  // JSON
};
using ReplyFn = std::function<void(HttpReply)>;

struct FoxgloveChannel {
  uint32_t id = 0;
  std::string topic;
  std::string schema_name;  // the Protobuf message's full name
};

struct WebOptions {
  std::string console_address = "127.0.0.1";
  uint16_t console_port = 8080;  // 0: any free port
  std::string foxglove_address = "127.0.0.1";
  uint16_t foxglove_port = 8765;  // 0: any free port
  bool foxglove = true;
  std::string token;
  std::string assets_dir;  // index.html, console.js, console.css
  std::vector<FoxgloveChannel> channels;
  std::string schema;  // serialized FileDescriptorSet of every channel's type
};

struct WebHandlers {
  // POST /api/<name> (after the token): `reply` may be called later, from any thread.
  std::function<void(const std::string& name, const std::string& body, ReplyFn reply)> command;
  // GET /api/snapshot and /api/info (after the token).
  std::function<std::string()> snapshot;
  std::function<std::string()> info;
};

// Traffic counters, for the station's STATS line and tests.
struct WebCounters {
  long long http_requests = 0, forbidden = 0, console_clients = 0, foxglove_clients = 0;
  long long console_frames = 0, foxglove_frames = 0, foxglove_dropped = 0;
};

class WebServer {
 public:
  WebServer(WebOptions o, WebHandlers h);
  ~WebServer();
  // Binds both servers and starts the I/O thread; throws std::runtime_error
  // naming the address on failure.
  void start();
  void stop();
  uint16_t consolePort() const;
  uint16_t foxglovePort() const;
  // To every console WebSocket client (a slow one gets only the newest).
  void broadcastConsole(const std::string& json);
  // To every Foxglove client subscribed to this channel.
  void publishFoxglove(uint32_t channel_id, uint64_t receive_ns, const std::string& payload);
  WebCounters counters() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// The token given by an API request: "Authorization: Bearer T", the
// X-Holdfast-Token header, or (WebSocket only, browsers cannot set headers
// there) ?token=T. Pure, for tests.
std::string queryParameter(const std::string& target, const std::string& name);
// Constant-time comparison; an empty expected token matches nothing.
bool tokenMatches(const std::string& given, const std::string& expected);
// Foxglove protocol messages (pure, for tests).
std::string foxgloveServerInfo(const std::string& session_id);
std::string foxgloveAdvertise(const std::vector<FoxgloveChannel>& channels, const std::string& schema);
std::string foxgloveMessageData(uint32_t subscription_id, uint64_t receive_ns, const std::string& payload);
std::string base64(const std::string& bytes);

}  // namespace holdfast::station
