#include "services/link/link_node.h"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <spdlog/spdlog.h>

#include <memory>

#include "common/util/json.h"
#include "idl/EventPubSubTypes.h"
#include "idl/LinkAllocatorStatusPubSubTypes.h"
#include "idl/LinkControllerStatusPubSubTypes.h"
#include "idl/OperatorCommandPubSubTypes.h"
#include "idl/SetpointPubSubTypes.h"
#include "idl/VehicleStatePubSubTypes.h"

namespace holdfast::service {

namespace t = transport::topic;

namespace {

// One topic relayed from one participant to the other. Only what the reader
// accepted is written (finite, well-formed: common/transport validates every
// sample), exactly as it came: source, epoch, sequence and step unchanged,
// so the vehicle judges a relayed command as it would the operator's own.
class Relay {
 public:
  virtual ~Relay() = default;
  virtual long long pump() = 0;
  // Matched on the vehicle's side (what READY waits for).
  virtual bool insideMatched() const = 0;
  virtual int linkMatched() const = 0;
  virtual std::string json() const = 0;
};

template <typename T>
class RelayOf : public Relay {
 public:
  // to_topside: inside reader -> link writer; else link reader -> inside writer.
  RelayOf(const char* topic, bool to_topside, transport::Participant& inside, transport::Participant& link,
          const std::string& in_qos, const std::string& out_qos, transport::Notifier* n)
      : topic_(topic), to_topside_(to_topside) {
    transport::Participant& from = to_topside ? inside : link;
    transport::Participant& to = to_topside ? link : inside;
    in_ = from.reader<T>(topic, in_qos, n, transport::Ordering::kAny);
    out_ = to.writer<T>(topic, out_qos);
  }
  long long pump() override {
    long long k = 0;
    T s;
    while (in_->take(&s)) {
      out_->write(s);
      ++k;
    }
    relayed_ += k;
    return k;
  }
  bool insideMatched() const override { return to_topside_ ? in_->matchedWriters() >= 1 : out_->matchedReaders() >= 1; }
  int linkMatched() const override { return to_topside_ ? out_->matchedReaders() : in_->matchedWriters(); }
  std::string json() const override {
    JsonWriter j;
    j.beginObject().field("topic", std::string(topic_)).field("to", std::string(to_topside_ ? "topside" : "vehicle"));
    j.field("relayed", relayed_).key("in").raw(countersJson(in_->counters())).endObject();
    return j.str();
  }

 private:
  const char* topic_;
  bool to_topside_;
  std::unique_ptr<transport::Reader<T>> in_;
  std::unique_ptr<transport::Writer<T>> out_;
  long long relayed_ = 0;
};

// This computer's IPv4 addresses, "name address" each, for the message.
std::vector<std::pair<std::string, std::string>> localAddresses() {
  std::vector<std::pair<std::string, std::string>> out;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return out;
  for (ifaddrs* i = list; i != nullptr; i = i->ifa_next) {
    if (i->ifa_addr == nullptr || i->ifa_addr->sa_family != AF_INET) continue;
    char buf[INET_ADDRSTRLEN] = {};
    inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(i->ifa_addr)->sin_addr, buf, sizeof buf);
    out.emplace_back(i->ifa_name, buf);
  }
  freeifaddrs(list);
  return out;
}

}  // namespace

void addLinkOptions(CLI::App* app, LinkOptions* o) {
  addCommonOptions(app, o);
  app->add_option("--link-peer", o->link_peers, "The topside's IPv4 address on the link (repeatable; default $HOLDFAST_LINK_PEERS)")
      ->delimiter(',');
  app->add_option("--link-interface", o->link_interfaces,
                  "This computer's IPv4 address on the link (default $HOLDFAST_LINK_INTERFACE)")
      ->delimiter(',');
  app->add_option("--link-profile", o->link_profile, "Participant profile of the link participant in --dds-profile")
      ->capture_default_str();
}

transport::ParticipantOptions linkParticipantOptions(const std::string& name, const LinkOptions& o) {
  transport::ParticipantOptions p = participantOptions(name, o);
  p.participant_profile = o.link_profile;
  p.peers = o.link_peers.empty() ? transport::listFromEnvironment("HOLDFAST_LINK_PEERS") : o.link_peers;
  p.interfaces = o.link_interfaces.empty() ? transport::listFromEnvironment("HOLDFAST_LINK_INTERFACE") : o.link_interfaces;
  if (p.peers.empty()) {
    throw transport::TransportError("no topside address for the link: give --link-peer ADDR or HOLDFAST_LINK_PEERS (deploy/systemd/vehicle.env)");
  }
  if (p.interfaces.empty()) {
    throw transport::TransportError(
        "no address of this computer on the link: give --link-interface ADDR or HOLDFAST_LINK_INTERFACE (deploy/systemd/vehicle.env)");
  }
  // Fast DDS binds nothing for an allow-listed address no interface has,
  // and the bridge would wait forever, silently: say so instead (systemd
  // restarts it until the interface is up).
  const auto local = localAddresses();
  for (const std::string& a : p.interfaces) {
    bool found = false;
    std::string have;
    for (const auto& [dev, addr] : local) {
      found = found || addr == a;
      have += (have.empty() ? "" : ", ") + dev + " " + addr;
    }
    if (!found) {
      throw transport::TransportError("--link-interface " + a + " is not an address of this computer (it has: " + have +
                                      "); is the link's interface up?");
    }
  }
  return p;
}

int runLink(const LinkOptions& o) {
  const std::string name = "holdfast-link";
  loadConfigOrExit(name, o.config_file);  // validated like every service's; nothing in it changes the relay
  const transport::ParticipantOptions lo = linkParticipantOptions(name, o);
  auto inside = makeParticipant(name, o);
  std::unique_ptr<transport::Participant> link;
  try {
    link = std::make_unique<transport::Participant>(lo);
  } catch (const transport::TransportError& e) {
    std::fprintf(stderr, "%s: the link participant (profile '%s'): %s\n", name.c_str(), lo.participant_profile.c_str(), e.what());
    return 2;
  }
  transport::Notifier notifier;
  std::vector<std::unique_ptr<Relay>> relays;
  // To the topside: the link-sized topics only (issue #13), each with the
  // topside's QoS (best effort without liveliness; events reliable).
  relays.push_back(std::make_unique<RelayOf<msg::VehicleState>>(t::kVehicleStateTelemetry, true, *inside, *link, "link", "link", &notifier));
  relays.push_back(
      std::make_unique<RelayOf<msg::LinkControllerStatus>>(t::kControllerStatusLink, true, *inside, *link, "link", "link", &notifier));
  relays.push_back(
      std::make_unique<RelayOf<msg::LinkAllocatorStatus>>(t::kAllocatorStatusLink, true, *inside, *link, "link", "link", &notifier));
  relays.push_back(std::make_unique<RelayOf<msg::Event>>(t::kEvent, true, *inside, *link, "events", "events", &notifier));
  // To the vehicle: the operator's setpoints, commands and heartbeat.
  relays.push_back(std::make_unique<RelayOf<msg::Setpoint>>(t::kSetpoint, false, *inside, *link, "setpoint", "setpoint", &notifier));
  relays.push_back(
      std::make_unique<RelayOf<msg::OperatorCommand>>(t::kOperatorCommand, false, *inside, *link, "operator", "operator", &notifier));

  // Ready when the vehicle's side is matched; the topside may come and go.
  const auto inside_ready = [&] {
    for (const auto& r : relays) {
      if (!r->insideMatched()) return false;
    }
    return true;
  };
  if (!waitFor(notifier, o.ready_timeout_s, inside_ready)) {
    spdlog::error("{}: the vehicle's publishers and subscribers of the link topics not matched within {} s", name, o.ready_timeout_s);
    return stopRequested() ? 0 : 1;
  }
  announceReady(name);
  int topside = -1;
  while (!stopRequested()) {
    notifier.waitUntil(Clock::now() + std::chrono::milliseconds(100));
    for (auto& r : relays) r->pump();
    const int now = relays.front()->linkMatched();
    if (now != topside) {
      spdlog::info("{}: {} topside reader{} of the state telemetry", name, now, now == 1 ? "" : "s");
      topside = now;
    }
  }
  JsonWriter j;
  j.beginObject().key("relays").beginArray();
  for (const auto& r : relays) j.raw(r->json());
  j.endArray().endObject();
  announceStats(name, j.str(), *inside);
  return 0;
}

}  // namespace holdfast::service
