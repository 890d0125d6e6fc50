#include "services/station/web_server.h"

#include <google/protobuf/util/json_util.h>

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "common/util/json.h"
#include "services/station/station_api.pb.h"

namespace holdfast::station {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

constexpr const char* kFoxgloveSubprotocol = "foxglove.websocket.v1";

// ------------------------------------------------------------- pure helpers

std::string queryParameter(const std::string& target, const std::string& name) {
  const size_t q = target.find('?');
  if (q == std::string::npos) return "";
  std::stringstream ss(target.substr(q + 1));
  std::string kv;
  while (std::getline(ss, kv, '&')) {
    const size_t eq = kv.find('=');
    if (kv.substr(0, eq) == name) return eq == std::string::npos ? "" : kv.substr(eq + 1);
  }
  return "";
}

bool tokenMatches(const std::string& given, const std::string& expected) {
  if (expected.empty() || given.size() != expected.size()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < given.size(); ++i) diff |= static_cast<unsigned char>(given[i] ^ expected[i]);
  return diff == 0;
}

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const uint32_t v = (static_cast<uint8_t>(in[i]) << 16) | (static_cast<uint8_t>(in[i + 1]) << 8) |
                       static_cast<uint8_t>(in[i + 2]);
    out += t[v >> 18];
    out += t[(v >> 12) & 63];
    out += t[(v >> 6) & 63];
    out += t[v & 63];
  }
  if (i + 1 == in.size()) {
    const uint32_t v = static_cast<uint8_t>(in[i]) << 16;
    out += t[v >> 18];
    out += t[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == in.size()) {
    const uint32_t v = (static_cast<uint8_t>(in[i]) << 16) | (static_cast<uint8_t>(in[i + 1]) << 8);
    out += t[v >> 18];
    out += t[(v >> 12) & 63];
    out += t[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

std::string foxgloveServerInfo(const std::string& session_id) {
  JsonWriter j;
  j.beginObject().field("op", "serverInfo").field("name", "holdfast-station");
  j.key("capabilities").beginArray().endArray();
  j.key("metadata").beginObject().field("project", "holdfast").endObject();
  j.field("sessionId", session_id).endObject();
  return j.str();
}

std::string foxgloveAdvertise(const std::vector<FoxgloveChannel>& channels, const std::string& schema) {
  const std::string b64 = base64(schema);
  JsonWriter j;
  j.beginObject().field("op", "advertise").key("channels").beginArray();
  for (const auto& c : channels) {
    j.beginObject().field("id", static_cast<long long>(c.id)).field("topic", c.topic).field("encoding", "protobuf");
    j.field("schemaName", c.schema_name).field("schema", b64).field("schemaEncoding", "protobuf").endObject();
  }
  j.endArray().endObject();
  return j.str();
}

std::string foxgloveMessageData(uint32_t subscription_id, uint64_t receive_ns, const std::string& payload) {
  std::string out(1 + 4 + 8, '\0');
  out[0] = 0x01;
  for (int i = 0; i < 4; ++i) out[1 + i] = static_cast<char>((subscription_id >> (8 * i)) & 0xff);
  for (int i = 0; i < 8; ++i) out[5 + i] = static_cast<char>((receive_ns >> (8 * i)) & 0xff);
  return out + payload;
}

namespace {

std::string errorJson(const std::string& what) { return JsonWriter().beginObject().field("error", what).endObject().str(); }

std::string contentType(const std::string& path) {
  auto ends = [&](const char* e) {
    const std::string s(e);
    return path.size() >= s.size() && path.compare(path.size() - s.size(), s.size(), s) == 0;
  };
  if (ends(".html")) return "text/html; charset=utf-8";
  if (ends(".js")) return "text/javascript; charset=utf-8";
  if (ends(".css")) return "text/css; charset=utf-8";
  if (ends(".png")) return "image/png";
  if (ends(".svg")) return "image/svg+xml";
  return "application/octet-stream";
}

// An asset name the page may ask for: one path segment of [A-Za-z0-9._-],
// no leading dot (no traversal, no hidden files).
bool safeAssetName(const std::string& n) {
  if (n.empty() || n[0] == '.' || n.size() > 64) return false;
  for (char c : n) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) return false;
  }
  return true;
}

}  // namespace

// ------------------------------------------------------------------ sessions

class WsSession;

struct WebServer::Impl {
  WebOptions o;
  WebHandlers h;
  net::io_context ioc{1};
  tcp::acceptor console{ioc}, foxglove{ioc};
  std::thread thread;
  std::mutex mu;  // the client sets and counters
  std::set<std::shared_ptr<WsSession>> console_clients, foxglove_clients;
  WebCounters counters;
  std::string session_id = std::to_string(std::chrono::system_clock::now().time_since_epoch().count());

  void accept(tcp::acceptor& a, bool is_foxglove);
  void bind(tcp::acceptor& a, const std::string& address, uint16_t port, const char* what);
  void add(const std::shared_ptr<WsSession>& s, bool is_foxglove);
  void remove(const std::shared_ptr<WsSession>& s);
  void count(long long WebCounters::*field, long long n = 1) {
    std::lock_guard<std::mutex> l(mu);
    counters.*field += n;
  }
};

// A WebSocket client: a write queue (one write in flight), a read loop.
// Console clients get the newest snapshot only; Foxglove clients a bounded
// queue of frames (overflow dropped and counted).
class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket&& s, WebServer::Impl* server, bool foxglove)
      : ws_(std::move(s)), server_(server), foxglove_(foxglove) {}

  void run(http::request<http::string_body> req) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    const bool fox = foxglove_;
    ws_.set_option(websocket::stream_base::decorator([fox](websocket::response_type& res) {
      res.set(http::field::server, "holdfast-station");
      if (fox) res.set(http::field::sec_websocket_protocol, kFoxgloveSubprotocol);
    }));
    ws_.async_accept(req, beast::bind_front_handler(&WsSession::onAccept, shared_from_this()));
  }

  // Any thread.
  void send(std::string data, bool binary, bool replace_text) {
    net::post(ws_.get_executor(), [self = shared_from_this(), data = std::move(data), binary, replace_text]() mutable {
      self->enqueue(std::move(data), binary, replace_text);
    });
  }

  // Any thread: the subscription of this client to a channel, or 0.
  bool subscription(uint32_t channel, uint32_t* id) {
    std::lock_guard<std::mutex> l(sub_mu_);
    const auto it = subs_by_channel_.find(channel);
    if (it == subs_by_channel_.end()) return false;
    *id = it->second;
    return true;
  }

  void close() {
    net::post(ws_.get_executor(), [self = shared_from_this()] {
      beast::error_code ec;
      beast::get_lowest_layer(self->ws_).socket().close(ec);
    });
  }

 private:
  void onAccept(beast::error_code ec) {
    if (ec) return;
    server_->add(shared_from_this(), foxglove_);
    if (foxglove_) {
      enqueue(foxgloveServerInfo(server_->session_id), false, false);
      enqueue(foxgloveAdvertise(server_->o.channels, server_->o.schema), false, false);
    }
    read();
  }

  void read() { ws_.async_read(in_, beast::bind_front_handler(&WsSession::onRead, shared_from_this())); }

  void onRead(beast::error_code ec, size_t) {
    if (ec) {
      server_->remove(shared_from_this());
      return;
    }
    if (foxglove_ && ws_.got_text()) handleFoxglove(beast::buffers_to_string(in_.data()));
    in_.consume(in_.size());
    read();
  }

  void handleFoxglove(const std::string& text) {
    FoxgloveClientMessage m;
    google::protobuf::util::JsonParseOptions opt;
    opt.ignore_unknown_fields = true;
    if (!google::protobuf::util::JsonStringToMessage(text, &m, opt).ok()) {
      enqueue(JsonWriter().beginObject().field("op", "status").field("level", 2).field("message", "not a JSON message this server reads").endObject().str(), false, false);
      return;
    }
    std::lock_guard<std::mutex> l(sub_mu_);
    if (m.op() == "subscribe") {
      for (const auto& s : m.subscriptions()) {
        bool known = false;
        for (const auto& c : server_->o.channels) known = known || c.id == s.channel_id();
        if (!known) continue;
        subs_by_channel_[s.channel_id()] = s.id();
      }
    } else if (m.op() == "unsubscribe") {
      for (uint32_t id : m.subscription_ids()) {
        for (auto it = subs_by_channel_.begin(); it != subs_by_channel_.end();) {
          it = it->second == id ? subs_by_channel_.erase(it) : std::next(it);
        }
      }
    }
  }

  void enqueue(std::string data, bool binary, bool replace_text) {
    if (replace_text) {
      // The console's snapshot: only the newest is worth sending.
      for (auto it = queue_.begin(); it != queue_.end();) {
        it = (it != queue_.begin() || !writing_) && !it->second ? queue_.erase(it) : std::next(it);
      }
    } else if (binary && queue_.size() >= 512) {
      server_->count(&WebCounters::foxglove_dropped);
      return;
    }
    queue_.emplace_back(std::move(data), binary);
    if (!writing_) write();
  }

  void write() {
    writing_ = true;
    ws_.binary(queue_.front().second);
    ws_.async_write(net::buffer(queue_.front().first), beast::bind_front_handler(&WsSession::onWrite, shared_from_this()));
  }

  void onWrite(beast::error_code ec, size_t) {
    writing_ = false;
    if (ec) {
      queue_.clear();
      server_->remove(shared_from_this());
      return;
    }
    server_->count(foxglove_ ? &WebCounters::foxglove_frames : &WebCounters::console_frames);
    queue_.pop_front();
    if (!queue_.empty()) write();
  }

  websocket::stream<beast::tcp_stream> ws_;
  WebServer::Impl* server_;
  bool foxglove_;
  beast::flat_buffer in_;
  std::deque<std::pair<std::string, bool>> queue_;
  bool writing_ = false;
  std::mutex sub_mu_;
  std::map<uint32_t, uint32_t> subs_by_channel_;  // channel id -> subscription id
};

// One HTTP connection: reads requests, answers them (an API command maybe
// later), hands a WebSocket upgrade to a WsSession.
class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& s, WebServer::Impl* server, bool foxglove)
      : stream_(std::move(s)), server_(server), foxglove_(foxglove) {}
  void run() { read(); }

 private:
  void read() {
    parser_.emplace();
    parser_->body_limit(64 * 1024);
    stream_.expires_after(std::chrono::seconds(60));
    http::async_read(stream_, buffer_, *parser_, beast::bind_front_handler(&HttpSession::onRead, shared_from_this()));
  }

  void onRead(beast::error_code ec, size_t) {
    if (ec) {
      if (ec != http::error::end_of_stream) return;
      beast::error_code ignored;
      stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
      return;
    }
    http::request<http::string_body> req = parser_->release();
    server_->count(&WebCounters::http_requests);
    const std::string target(req.target());
    const std::string path = target.substr(0, target.find('?'));
    if (websocket::is_upgrade(req)) {
      upgrade(std::move(req), target, path);
      return;
    }
    if (foxglove_) {
      reply(req, {400, errorJson("this is the Foxglove WebSocket server (subprotocol foxglove.websocket.v1)")});
      return;
    }
    if (path.rfind("/api/", 0) == 0) {
      api(std::move(req), path.substr(5));
      return;
    }
    asset(req, path);
  }

  void upgrade(http::request<http::string_body> req, const std::string& target, const std::string& path) {
    if (foxglove_) {
      const std::string offered(req[http::field::sec_websocket_protocol]);
      if (offered.find(kFoxgloveSubprotocol) == std::string::npos) {
        reply(req, {400, errorJson("the client must offer the subprotocol foxglove.websocket.v1")});
        return;
      }
    } else {
      if (path != "/ws") {
        reply(req, {404, errorJson("no WebSocket at " + path + " (the live view is /ws)")});
        return;
      }
      if (!tokenMatches(queryParameter(target, "token"), server_->o.token)) {
        server_->count(&WebCounters::forbidden);
        reply(req, {403, errorJson("missing or wrong token (?token=)")});
        return;
      }
    }
    stream_.expires_never();
    std::make_shared<WsSession>(stream_.release_socket(), server_, foxglove_)->run(std::move(req));
  }

  // The token first, before the method, the path or the body is looked at.
  void api(http::request<http::string_body> req, const std::string& name) {
    std::string given(req[http::field::authorization]);
    if (given.rfind("Bearer ", 0) == 0) {
      given = given.substr(7);
    } else {
      given = std::string(req["X-Holdfast-Token"]);
    }
    if (!tokenMatches(given, server_->o.token)) {
      server_->count(&WebCounters::forbidden);
      reply(req, {403, errorJson("missing or wrong token: send \"Authorization: Bearer TOKEN\" (the station printed it at start)")});
      return;
    }
    if (name == "snapshot" || name == "info") {
      if (req.method() != http::verb::get) {
        reply(req, {405, errorJson("/api/" + name + " is GET only")});
        return;
      }
      reply(req, {200, name == "snapshot" ? server_->h.snapshot() : server_->h.info()});
      return;
    }
    static const std::set<std::string> kCommands = {"setpoint", "arm", "disarm", "estop", "reset"};
    if (kCommands.count(name) == 0) {
      reply(req, {404, errorJson("no API /api/" + name + " (commands: setpoint, arm, disarm, estop, reset; GET snapshot, info)")});
      return;
    }
    if (req.method() != http::verb::post) {
      reply(req, {405, errorJson("/api/" + name + " is a command: POST only")});
      return;
    }
    // Answered when the vehicle echoes it, refuses it, or the time is up.
    auto self = shared_from_this();
    auto keep = std::make_shared<http::request<http::string_body>>(std::move(req));
    stream_.expires_never();
    server_->h.command(name, keep->body(), [self, keep](HttpReply r) {
      net::post(self->stream_.get_executor(), [self, keep, r = std::move(r)] { self->reply(*keep, r); });
    });
  }

  void asset(const http::request<http::string_body>& req, const std::string& path) {
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      reply(req, {405, errorJson("GET only")});
      return;
    }
    const std::string name = path == "/" ? "index.html" : path.substr(1);
    if (!safeAssetName(name)) {
      reply(req, {404, errorJson("not found: " + path)});
      return;
    }
    std::ifstream in(server_->o.assets_dir + "/" + name, std::ios::binary);
    if (!in) {
      reply(req, {404, errorJson("not found: " + path)});
      return;
    }
    std::stringstream ss;
    ss << in.rdbuf();
    auto res = std::make_shared<http::response<http::string_body>>(http::status::ok, req.version());
    res->set(http::field::server, "holdfast-station");
    res->set(http::field::content_type, contentType(name));
    res->set(http::field::cache_control, "no-cache");
    res->keep_alive(req.keep_alive());
    res->body() = ss.str();
    res->prepare_payload();
    send(res);
  }

  void reply(const http::request<http::string_body>& req, const HttpReply& r) {
    auto res = std::make_shared<http::response<http::string_body>>(static_cast<http::status>(r.status), req.version());
    res->set(http::field::server, "holdfast-station");
    res->set(http::field::content_type, "application/json");
    res->set(http::field::cache_control, "no-store");
    res->keep_alive(req.keep_alive());
    res->body() = r.body + "\n";
    res->prepare_payload();
    send(res);
  }

  void send(const std::shared_ptr<http::response<http::string_body>>& res) {
    stream_.expires_after(std::chrono::seconds(30));
    http::async_write(stream_, *res, [self = shared_from_this(), res](beast::error_code ec, size_t) {
      if (ec) return;
      if (res->need_eof()) {
        beast::error_code ignored;
        self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
        return;
      }
      self->read();
    });
  }

  beast::tcp_stream stream_;
  WebServer::Impl* server_;
  bool foxglove_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

void WebServer::Impl::accept(tcp::acceptor& a, bool is_foxglove) {
  a.async_accept(net::make_strand(ioc), [this, &a, is_foxglove](beast::error_code ec, tcp::socket s) {
    if (ec == net::error::operation_aborted) return;
    if (!ec) std::make_shared<HttpSession>(std::move(s), this, is_foxglove)->run();
    accept(a, is_foxglove);
  });
}

void WebServer::Impl::bind(tcp::acceptor& a, const std::string& address, uint16_t port, const char* what) {
  beast::error_code ec;
  const auto addr = net::ip::make_address(address, ec);
  if (ec) throw std::runtime_error(std::string(what) + ": '" + address + "' is not an IP address");
  const tcp::endpoint ep(addr, port);
  a.open(ep.protocol(), ec);
  if (!ec) a.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) a.bind(ep, ec);
  if (!ec) a.listen(net::socket_base::max_listen_connections, ec);
  if (ec) throw std::runtime_error(std::string(what) + ": cannot listen on " + address + ":" + std::to_string(port) + ": " + ec.message());
}

void WebServer::Impl::add(const std::shared_ptr<WsSession>& s, bool is_foxglove) {
  std::lock_guard<std::mutex> l(mu);
  (is_foxglove ? foxglove_clients : console_clients).insert(s);
  ++(is_foxglove ? counters.foxglove_clients : counters.console_clients);
}

void WebServer::Impl::remove(const std::shared_ptr<WsSession>& s) {
  std::lock_guard<std::mutex> l(mu);
  console_clients.erase(s);
  foxglove_clients.erase(s);
}

WebServer::WebServer(WebOptions o, WebHandlers h) : impl_(std::make_unique<Impl>()) {
  impl_->o = std::move(o);
  impl_->h = std::move(h);
}

WebServer::~WebServer() { stop(); }

void WebServer::start() {
  impl_->bind(impl_->console, impl_->o.console_address, impl_->o.console_port, "--listen");
  impl_->accept(impl_->console, false);
  if (impl_->o.foxglove) {
    impl_->bind(impl_->foxglove, impl_->o.foxglove_address, impl_->o.foxglove_port, "--foxglove");
    impl_->accept(impl_->foxglove, true);
  }
  impl_->thread = std::thread([this] { impl_->ioc.run(); });
}

void WebServer::stop() {
  if (!impl_->thread.joinable()) return;
  net::post(impl_->ioc, [this] {
    beast::error_code ec;
    impl_->console.close(ec);
    impl_->foxglove.close(ec);
    std::lock_guard<std::mutex> l(impl_->mu);
    for (const auto& s : impl_->console_clients) s->close();
    for (const auto& s : impl_->foxglove_clients) s->close();
  });
  // Pending work (a command reply, a close) gets 1 s, then the loop stops.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  impl_->ioc.stop();
  impl_->thread.join();
}

uint16_t WebServer::consolePort() const { return impl_->console.local_endpoint().port(); }
uint16_t WebServer::foxglovePort() const { return impl_->o.foxglove ? impl_->foxglove.local_endpoint().port() : 0; }

void WebServer::broadcastConsole(const std::string& json) {
  std::lock_guard<std::mutex> l(impl_->mu);
  for (const auto& s : impl_->console_clients) s->send(json, false, true);
}

void WebServer::publishFoxglove(uint32_t channel_id, uint64_t receive_ns, const std::string& payload) {
  std::lock_guard<std::mutex> l(impl_->mu);
  for (const auto& s : impl_->foxglove_clients) {
    uint32_t sub = 0;
    if (s->subscription(channel_id, &sub)) s->send(foxgloveMessageData(sub, receive_ns, payload), true, false);
  }
}

WebCounters WebServer::counters() const {
  std::lock_guard<std::mutex> l(impl_->mu);
  return impl_->counters;
}

}  // namespace holdfast::station
