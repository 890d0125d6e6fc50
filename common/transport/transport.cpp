#include "common/transport/transport.h"

#include "common/transport/domain.h"

#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/log/StdoutErrConsumer.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <arpa/inet.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "common/transport/checked_type.h"
#include "common/transport/fastdds_log.h"
#include "common/transport/security.h"
#include "idl/ActuatorCommandPubSubTypes.h"
#include "idl/AllocatorStatusPubSubTypes.h"
#include "idl/AttitudePubSubTypes.h"
#include "idl/DepthPubSubTypes.h"
#include "idl/DvlPubSubTypes.h"
#include "idl/ImuPubSubTypes.h"
#include "idl/NavigationStatePubSubTypes.h"
#include "idl/PositionFixPubSubTypes.h"
#include "idl/SensorSyncPubSubTypes.h"
#include "idl/ControllerStatusPubSubTypes.h"
#include "idl/DisturbancePubSubTypes.h"
#include "idl/SetpointPubSubTypes.h"
#include "idl/ThrustCommandPubSubTypes.h"
#include "idl/EventPubSubTypes.h"
#include "idl/OperatorCommandPubSubTypes.h"
#include "idl/VehicleHealthPubSubTypes.h"
#include "idl/LinkAllocatorStatusPubSubTypes.h"
#include "idl/LinkControllerStatusPubSubTypes.h"
#include "idl/VehicleStatePubSubTypes.h"

namespace holdfast::transport {

namespace dds = eprosima::fastdds::dds;
using namespace holdfast::msg;

// ---------------------------------------------------------------- validation

namespace {

template <size_t N>
bool finite(const std::array<double, N>& a) {
  for (double v : a) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

template <typename T>
struct TypeOf;
#define HOLDFAST_TOPIC_TYPE(T) \
  template <>                  \
  struct TypeOf<T> {           \
    using PubSub = CheckedType<T##PubSubType>; \
  };
HOLDFAST_TOPIC_TYPE(VehicleState)
HOLDFAST_TOPIC_TYPE(Disturbance)
HOLDFAST_TOPIC_TYPE(Setpoint)
HOLDFAST_TOPIC_TYPE(ThrustCommand)
HOLDFAST_TOPIC_TYPE(ActuatorCommand)
HOLDFAST_TOPIC_TYPE(ControllerStatus)
HOLDFAST_TOPIC_TYPE(AllocatorStatus)
HOLDFAST_TOPIC_TYPE(Imu)
HOLDFAST_TOPIC_TYPE(Attitude)
HOLDFAST_TOPIC_TYPE(Depth)
HOLDFAST_TOPIC_TYPE(Dvl)
HOLDFAST_TOPIC_TYPE(PositionFix)
HOLDFAST_TOPIC_TYPE(SensorSync)
HOLDFAST_TOPIC_TYPE(NavigationState)
HOLDFAST_TOPIC_TYPE(OperatorCommand)
HOLDFAST_TOPIC_TYPE(Event)
HOLDFAST_TOPIC_TYPE(VehicleHealth)
HOLDFAST_TOPIC_TYPE(LinkControllerStatus)
HOLDFAST_TOPIC_TYPE(LinkAllocatorStatus)
#undef HOLDFAST_TOPIC_TYPE

}  // namespace

template <>
bool allFinite(const VehicleState& s) {
  return std::isfinite(s.sim_time_s()) && finite(s.eta()) && finite(s.nu());
}
template <>
bool allFinite(const Disturbance& s) {
  return std::isfinite(s.sim_time_s()) && finite(s.tau_e()) && finite(s.current_velocity());
}
template <>
bool allFinite(const Setpoint& s) {
  return std::isfinite(s.sim_time_s()) && finite(s.eta_d());
}
template <>
bool allFinite(const ThrustCommand& s) {
  return std::isfinite(s.sim_time_s()) && finite(s.thrust()) && finite(s.wrench()) && std::isfinite(s.solve_time_ms());
}
template <>
bool allFinite(const ActuatorCommand& s) {
  return std::isfinite(s.sim_time_s()) && finite(s.thrust()) && finite(s.esc_us());
}
template <>
bool allFinite(const Imu& s) {
  return std::isfinite(s.sim_time_s()) && std::isfinite(s.measured_time_s()) && finite(s.gyro()) && finite(s.accel());
}
template <>
bool allFinite(const Attitude& s) {
  return std::isfinite(s.sim_time_s()) && std::isfinite(s.measured_time_s()) && finite(s.rpy());
}
template <>
bool allFinite(const Depth& s) {
  return std::isfinite(s.sim_time_s()) && std::isfinite(s.measured_time_s()) && std::isfinite(s.pressure_pa()) &&
         std::isfinite(s.depth_m());
}
template <>
bool allFinite(const Dvl& s) {
  return std::isfinite(s.sim_time_s()) && std::isfinite(s.measured_time_s()) && finite(s.velocity()) &&
         finite(s.covariance()) && std::isfinite(s.figure_of_merit()) && std::isfinite(s.altitude_m());
}
template <>
bool allFinite(const PositionFix& s) {
  return std::isfinite(s.sim_time_s()) && std::isfinite(s.measured_time_s()) && finite(s.position()) &&
         std::isfinite(s.sigma_m());
}
template <>
bool allFinite(const SensorSync& s) {
  return std::isfinite(s.sim_time_s());
}
template <>
bool allFinite(const NavigationState& s) {
  return std::isfinite(s.sim_time_s()) && finite(s.eta()) && finite(s.nu()) && finite(s.covariance()) &&
         finite(s.age_s()) && finite(s.gyro_bias()) && finite(s.accel_bias()) &&
         std::isfinite(s.heading_bias()) && std::isfinite(s.horizontal_sigma_m());
}
template <>
bool allFinite(const ControllerStatus& s) {
  return std::isfinite(s.sim_time_s()) && std::isfinite(s.cost()) && std::isfinite(s.contraction_margin()) &&
         std::isfinite(s.lyapunov()) && std::isfinite(s.solve_time_ms()) && std::isfinite(s.modelled_solve_ms()) &&
         finite(s.disturbance_estimate()) &&
         finite(s.integral()) && finite(s.eta_d()) && std::isfinite(s.setpoint_age_s()) && finite(s.target());
}
template <>
bool allFinite(const OperatorCommand&) {
  return true;
}
template <>
bool allFinite(const Event& s) {
  return std::isfinite(s.t_s());
}
template <>
bool allFinite(const VehicleHealth& s) {
  return std::isfinite(s.sim_time_s()) && std::isfinite(s.battery_v());
}
template <>
bool allFinite(const LinkControllerStatus& s) {
  return std::isfinite(s.sim_time_s()) && std::isfinite(s.solve_time_ms()) && finite(s.eta_d()) && finite(s.target()) &&
         std::isfinite(s.setpoint_age_s());
}
template <>
bool allFinite(const LinkAllocatorStatus& s) {
  for (float u : s.thrust()) {
    if (!std::isfinite(u)) return false;
  }
  return true;
}
template <>
bool allFinite(const AllocatorStatus& s) {
  return std::isfinite(s.sim_time_s()) && finite(s.unallocated()) && std::isfinite(s.command_age_s());
}

// ---------------------------------------------------------------- notifier

void Notifier::notify() {
  {
    std::lock_guard<std::mutex> lock(m_);
    pending_ = true;
  }
  cv_.notify_all();
}

void Notifier::notifyData() {
  if (inline_.load()) {
    runInline();
    return;
  }
  if (data_wakeups_.load(std::memory_order_relaxed)) {
    notify();
    return;
  }
  std::lock_guard<std::mutex> lock(m_);
  pending_ = true;  // for the loop's next look; no wake
}

void Notifier::setInline(std::function<void()> body) {
  std::lock_guard<std::mutex> lock(body_m_);  // waits for a running body
  body_ = std::move(body);
  inline_ = static_cast<bool>(body_);
}

void Notifier::runInline() {
  // A caller that finds the body running leaves `again_` for the thread
  // running it, which looks at it after its run and goes once more.
  again_ = true;
  while (again_.load()) {
    std::unique_lock<std::mutex> lock(body_m_, std::try_to_lock);
    if (!lock.owns_lock()) return;
    again_ = false;
    if (!body_ || failed_) return;
    try {
      body_();
    } catch (...) {
      failed_ = std::current_exception();  // for the loop, not a DDS thread
      return;
    }
  }
}

void Notifier::runInlineFromLoop() {
  runInline();
  std::lock_guard<std::mutex> lock(body_m_);
  if (failed_) std::rethrow_exception(failed_);
}

bool Notifier::waitUntil(std::chrono::steady_clock::time_point deadline) {
  std::unique_lock<std::mutex> lock(m_);
  const bool got = cv_.wait_until(lock, deadline, [&] { return pending_; });
  pending_ = false;
  return got;
}

// ---------------------------------------------------------------- participant

// The remote participants this one has discovered (by name), for the
// station's and the link bridge's diagnostics.
class DiscoveryListener : public dds::DomainParticipantListener {
 public:
  void on_participant_discovery(dds::DomainParticipant*, eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Status = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
    std::ostringstream guid;
    guid << info.info.m_guid;
    std::lock_guard<std::mutex> l(mu_);
    if (info.status == Status::DISCOVERED_PARTICIPANT) {
      seen_[guid.str()] = info.info.m_participantName.to_string();
    } else if (info.status == Status::REMOVED_PARTICIPANT || info.status == Status::DROPPED_PARTICIPANT) {
      seen_.erase(guid.str());
    }
  }
  std::vector<std::string> names() const {
    std::lock_guard<std::mutex> l(mu_);
    std::vector<std::string> out;
    for (const auto& kv : seen_) out.push_back(kv.second);
    std::sort(out.begin(), out.end());
    return out;
  }

 private:
  mutable std::mutex mu_;
  std::map<std::string, std::string> seen_;
};

// What is left of a participant's exit_flush_s: its writers' destructors take
// their waits from it (one budget, however many writers a dead reader holds).
struct FlushBudget {
  std::mutex mutex;
  std::chrono::steady_clock::duration left{};
  std::string participant;
  double waited_s = 0.0;
  std::vector<std::string> abandoned;  // the topics of the writers left undeleted
};

std::atomic<bool> g_writers_abandoned{false};

struct Participant::Impl {
  DiscoveryListener discovery;
  std::shared_ptr<FlushBudget> flush = std::make_shared<FlushBudget>();
  dds::DomainParticipant* participant = nullptr;
  dds::Publisher* publisher = nullptr;
  dds::Subscriber* subscriber = nullptr;
  std::map<std::string, dds::Topic*> topics;
  std::set<std::string> types;
  // Per topic, what its writers wrote (shared by a topic's writers; kept
  // after a writer goes: writtenByTopic).
  std::map<std::string, std::shared_ptr<std::atomic<long long>>> written;
  std::mutex mutex;

  template <typename T>
  dds::Topic* topicFor(const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex);
    dds::TypeSupport type(new typename TypeOf<T>::PubSub());
    if (!types.count(type.get_type_name())) {
      if (type.register_type(participant) != ReturnCode_t::RETCODE_OK) {
        throw TransportError("cannot register type " + type.get_type_name());
      }
      types.insert(type.get_type_name());
    }
    auto it = topics.find(name);
    if (it != topics.end()) return it->second;
    dds::Topic* t = participant->create_topic(name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw TransportError("cannot create topic " + name);
    topics.emplace(name, t);
    return t;
  }
};

namespace {

// Fast DDS logs to stdout by default; stdout carries the services' READY and
// STATS lines, so everything it says goes to stderr, warnings and worse only.
// Drops what FastDdsLogFilter calls harmless (common/transport/fastdds_log.h).
class FilteredConsumer final : public dds::StdoutErrConsumer {
 public:
  void Consume(const dds::Log::Entry& entry) override {
    if (fastDdsLogFilter().suppress(entry.message)) return;
    dds::StdoutErrConsumer::Consume(entry);
  }
};

void routeFastDdsLog(bool warnings) {
  static std::once_flag once;
  std::call_once(once, [] {
    dds::Log::ClearConsumers();
    auto consumer = std::make_unique<FilteredConsumer>();
    consumer->stderr_threshold(dds::Log::Kind::Info);
    dds::Log::RegisterConsumer(std::move(consumer));
  });
  dds::Log::SetVerbosity(warnings ? dds::Log::Kind::Warning : dds::Log::Kind::Error);
}

void loadProfiles(const std::string& file) {
  static std::mutex m;
  static std::set<std::string> loaded;
  std::lock_guard<std::mutex> lock(m);
  if (file.empty() || loaded.count(file)) return;
  if (dds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK) {
    throw TransportError("cannot load the DDS profiles file '" + file + "' (missing or not valid Fast DDS XML)");
  }
  loaded.insert(file);
}

// The endpoint QoS shared by every participant profile file: qos.xml in the
// same directory (none when the file is itself qos.xml or there is none).
std::string qosFileBeside(const std::string& profiles_file) {
  if (profiles_file.empty()) return "";
  const std::filesystem::path p(profiles_file);
  if (p.filename() == "qos.xml") return "";
  const std::filesystem::path q = p.parent_path() / "qos.xml";
  return std::filesystem::exists(q) ? q.string() : "";
}

bool isIPv4(const std::string& a) {
  in_addr tmp{};
  return inet_pton(AF_INET, a.c_str(), &tmp) == 1;
}

// Initial peers and the interface allow-list of the profile's UDPv4
// transport, from the deployment (addresses are not QoS: they come from the
// command line or the environment file, deploy/README.md).
void applyAddresses(dds::DomainParticipantQos* qos, ParticipantOptions o) {
  if (o.peers.empty()) o.peers = listFromEnvironment("HOLDFAST_DDS_PEERS");
  if (o.interfaces.empty()) o.interfaces = listFromEnvironment("HOLDFAST_DDS_INTERFACES");
  for (const std::string& a : o.interfaces) {
    if (!isIPv4(a)) throw TransportError("DDS interface '" + a + "' is not an IPv4 address");
  }
  const auto& builtin = qos->wire_protocol().builtin;
  const bool unicast_only = !builtin.metatrafficUnicastLocatorList.empty() && builtin.metatrafficMulticastLocatorList.empty();
  if (o.peers.empty() && o.interfaces.empty()) {
    // SIL profile: its own discovery (multicast on loopback). A unicast-only
    // profile (vehicle.xml, topside.xml) with no peers would find no one.
    if (unicast_only && builtin.initialPeersList.empty()) {
      throw TransportError("DDS profiles file '" + o.profiles_file +
                           "' discovers by unicast only: give the other computer's address with --peer or "
                           "HOLDFAST_DDS_PEERS (and this computer's with --interface or HOLDFAST_DDS_INTERFACES)");
    }
    return;
  }
  // A profile that names its own interfaces (vehicle.xml's loopback-only
  // profile for the vehicle's processes) already knows its addresses; the
  // topside's address is for holdfast-link's profile (issue #13).
  for (const auto& t : qos->transport().user_transports) {
    auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(t);
    if (udp && !udp->interfaceWhiteList.empty()) {
      throw TransportError("DDS profile '" + o.participant_profile + "' of '" + o.profiles_file + "' names its own interfaces (" +
                           udp->interfaceWhiteList.front() + "): it takes no --peer or --interface (" +
                           (o.peers.empty() ? "" : "peer " + o.peers.front() + ", ") +
                           "from the flags or HOLDFAST_DDS_PEERS / HOLDFAST_DDS_INTERFACES); on the vehicle the link's addresses "
                           "are holdfast-link's --link-peer and --link-interface (HOLDFAST_LINK_PEERS, HOLDFAST_LINK_INTERFACE)");
    }
  }
  // Giving initial peers replaces Fast DDS' default multicast peer, so
  // this computer's other processes must be peers too: found at its own allowed
  // addresses (or loopback when all interfaces are allowed). Loopback is
  // not mixed with an allow-list: a socket bound to the link address
  // cannot send to 127.0.0.1 (EINVAL on every send).
  //
  // HOLDFAST_DDS_PEER_IDS=N (issue #13, a thin link): the other computer is
  // probed at its first N participant ids only, by explicit port, instead of
  // the transport's maxInitialPeersRange (16). Every participant announces
  // itself to every initial peer locator once a second, so the vehicle's
  // processes probing 16 ports of a topside that runs one station cost 16
  // times the discovery traffic the link needs. This computer's own
  // addresses keep the full range (its own processes; that traffic stays
  // off the link).
  int peer_ids = 0;
  if (const char* v = std::getenv("HOLDFAST_DDS_PEER_IDS"); v != nullptr && *v) {
    char* end = nullptr;
    const long n = std::strtol(v, &end, 10);
    if (end == v || *end != '\0' || n < 1 || n > 120) {
      throw TransportError(std::string("HOLDFAST_DDS_PEER_IDS='") + v + "' is not a participant count 1..120");
    }
    peer_ids = static_cast<int>(n);
  }
  const size_t remote = o.peers.size();
  if (o.interfaces.empty()) {
    o.peers.push_back("127.0.0.1");
  } else {
    o.peers.insert(o.peers.end(), o.interfaces.begin(), o.interfaces.end());
  }
  for (size_t i = 0; i < o.peers.size(); ++i) {
    const std::string& a = o.peers[i];
    if (!isIPv4(a)) throw TransportError("DDS initial peer '" + a + "' is not an IPv4 address");
    eprosima::fastrtps::rtps::Locator_t l;
    l.kind = LOCATOR_KIND_UDPv4;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(l, a);
    if (i < remote && peer_ids > 0) {
      // RTPS' well-known metatraffic unicast port: PB + DG * domain + d1 + PG * id.
      for (int id = 0; id < peer_ids; ++id) {
        l.port = static_cast<uint32_t>(7400 + 250 * o.domain + 10 + 2 * id);
        qos->wire_protocol().builtin.initialPeersList.push_back(l);
      }
    } else {
      qos->wire_protocol().builtin.initialPeersList.push_back(l);
    }
  }
  if (o.interfaces.empty()) return;
  bool found = false;
  for (auto& t : qos->transport().user_transports) {
    if (auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(t)) {
      for (const std::string& a : o.interfaces) udp->interfaceWhiteList.push_back(a);
      found = true;
    }
  }
  if (!found) {
    throw TransportError("DDS profiles file '" + o.profiles_file +
                         "' has no UDPv4 user transport to restrict to the given interfaces");
  }
}

}  // namespace

// A comma- or space-separated list from the environment.
std::vector<std::string> listFromEnvironment(const char* name) {
  std::vector<std::string> out;
  const char* v = std::getenv(name);
  if (v == nullptr) return out;
  std::string item;
  for (const char* p = v;; ++p) {
    if (*p == ',' || *p == ' ' || *p == '\0') {
      if (!item.empty()) out.push_back(item);
      item.clear();
      if (*p == '\0') break;
    } else {
      item += *p;
    }
  }
  return out;
}

Participant::Participant(const ParticipantOptions& options) : options_(options), impl_(std::make_unique<Impl>()) {
  if (options_.domain < 0 || options_.domain > 232) {
    throw TransportError("DDS domain id " + std::to_string(options_.domain) + " is outside 0..232");
  }
  routeFastDdsLog(options_.log_warnings);
  loadProfiles(qosFileBeside(options_.profiles_file));
  loadProfiles(options_.profiles_file);
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantQos qos = factory->get_default_participant_qos();
  if (!options_.profiles_file.empty() &&
      factory->get_participant_qos_from_profile(options_.participant_profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw TransportError("DDS profiles file '" + options_.profiles_file + "' has no participant profile '" +
                         options_.participant_profile + "'");
  }
  qos.name(options_.name);
  bool shm = qos.transport().use_builtin_transports;
  for (const auto& t : qos.transport().user_transports) {
    if (std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(t)) shm = true;
  }
  // Held from picking the id to creating the participant, and only when the
  // id is picked here (a profile's explicit id needs no lock).
  std::optional<ParticipantIdLock> id_lock;
  if (qos.wire_protocol().participant_id < 0) {
    id_lock.emplace(options_.domain);
    // Never a dead participant's ports (common/transport/domain.h).
    const auto& pp = qos.wire_protocol().port;
    RtpsPorts ports;
    ports.base = static_cast<int>(pp.portBase);
    ports.domain_gain = static_cast<int>(pp.domainIDGain);
    ports.participant_gain = static_cast<int>(pp.participantIDGain);
    ports.meta_unicast_offset = static_cast<int>(pp.offsetd1);
    ports.user_unicast_offset = static_cast<int>(pp.offsetd3);
    // Shared memory's port files matter only to a participant that uses it.
    qos.wire_protocol().participant_id = unusedParticipantId(options_.domain, ports, shm ? "/dev/shm" : "");
  }
  applyAddresses(&qos, options_);
  applyPrivacyProperties(&qos);
  if (!options_.security_dir.empty()) applySecurity(&qos, options_.security_dir, options_.name);
  // Only participant discovery goes to this listener; endpoint events stay
  // with each reader's and writer's own listener.
  dds::StatusMask none = dds::StatusMask::none();
  if (shm) fastDdsLogFilter().expectShmTransport();  // its first send's warning is harmless
  impl_->participant = factory->create_participant(options_.domain, qos, &impl_->discovery, none);
  if (impl_->participant == nullptr) {
    throw TransportError("cannot create a DDS participant on domain " + std::to_string(options_.domain) +
                         (options_.security_dir.empty() ? "" : " (check the security files in " + options_.security_dir + ")"));
  }
  impl_->flush->participant = options_.name;
  impl_->flush->left = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(std::max(0.0, options_.exit_flush_s)));
  impl_->publisher = impl_->participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  impl_->subscriber = impl_->participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (impl_->publisher == nullptr || impl_->subscriber == nullptr) {
    throw TransportError("cannot create a DDS publisher or subscriber");
  }
}

bool writersAbandoned() { return g_writers_abandoned; }

std::vector<std::string> Participant::discoveredParticipants() const { return impl_->discovery.names(); }

std::map<std::string, long long> Participant::writtenByTopic() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  std::map<std::string, long long> out;
  for (const auto& [topic, n] : impl_->written) out[topic] = n->load(std::memory_order_relaxed);
  return out;
}

Participant::~Participant() {
  {
    std::lock_guard<std::mutex> lock(impl_->flush->mutex);
    if (!impl_->flush->abandoned.empty()) {
      std::string topics;
      for (const auto& t : impl_->flush->abandoned) topics += (topics.empty() ? "" : ", ") + t;
      std::fprintf(stderr, "%s: a reader did not acknowledge the last samples of %s in %.1f s (a frozen or dead "
                   "reader): they may be missing from it\n", impl_->flush->participant.c_str(), topics.c_str(),
                   impl_->flush->waited_s);
      return;  // see Writer's destructor; the process ends without it (writersAbandoned)
    }
  }
  if (impl_->participant != nullptr) {
    impl_->participant->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(impl_->participant);
  }
}

// ---------------------------------------------------------------- writer

template <typename T>
struct Writer<T>::Impl {
  dds::Publisher* publisher = nullptr;
  dds::DataWriter* writer = nullptr;
  std::shared_ptr<FlushBudget> flush;
  std::shared_ptr<std::atomic<long long>> topic_written;  // Participant::writtenByTopic
};

template <typename T>
Writer<T>::Writer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

template <typename T>
Writer<T>::~Writer() {
  if (!impl_ || impl_->writer == nullptr) return;
  if (impl_->flush && written_ > 0 && matchedReaders() > 0) {
    // Serialised: the budget is what all the participant's writers wait.
    std::lock_guard<std::mutex> lock(impl_->flush->mutex);
    const auto start = std::chrono::steady_clock::now();
    const double left = std::max(0.0, std::chrono::duration<double>(impl_->flush->left).count());
    const bool acked = waitForAcknowledgments(left);  // 0: only whether they have
    const auto spent = std::chrono::steady_clock::now() - start;
    impl_->flush->left -= spent;
    impl_->flush->waited_s += std::chrono::duration<double>(spent).count();
    if (!acked) {
      // Fast DDS 2.9 spins for ever deleting a reliable writer that a reader
      // has not acknowledged (its periodic heartbeat runs over the history
      // the deletion is releasing: seen with the logger frozen at the end of
      // a lockstep run). Leave it, and its participant, to the process's end.
      impl_->flush->abandoned.push_back(impl_->writer->get_topic()->get_name());
      g_writers_abandoned = true;
      return;
    }
  }
  impl_->publisher->delete_datawriter(impl_->writer);
}

template <typename T>
bool Writer<T>::write(const T& sample) {
  T copy = sample;  // DataWriter::write takes a non-const pointer
  const bool ok = impl_->writer->write(&copy);
  if (ok) {
    ++written_;
    impl_->topic_written->fetch_add(1, std::memory_order_relaxed);
  }
  return ok;
}

template <typename T>
int Writer<T>::matchedReaders() const {
  dds::PublicationMatchedStatus st;
  impl_->writer->get_publication_matched_status(st);
  return st.current_count;
}

template <typename T>
bool Writer<T>::waitForAcknowledgments(double timeout_s) {
  eprosima::fastrtps::Duration_t d(timeout_s);
  return impl_->writer->wait_for_acknowledgments(d) == ReturnCode_t::RETCODE_OK;
}

template <typename T>
std::unique_ptr<Writer<T>> Participant::writer(const std::string& topic_name, const std::string& qos_profile) {
  auto impl = std::make_unique<typename Writer<T>::Impl>();
  impl->publisher = impl_->publisher;
  impl->flush = impl_->flush;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    auto& n = impl_->written[topic_name];
    if (!n) n = std::make_shared<std::atomic<long long>>(0);
    impl->topic_written = n;
  }
  dds::Topic* t = impl_->topicFor<T>(topic_name);
  impl->writer = impl_->publisher->create_datawriter_with_profile(t, qos_profile);
  if (impl->writer == nullptr) {
    throw TransportError("cannot create a writer on " + topic_name + " with QoS profile '" + qos_profile + "'");
  }
  return std::make_unique<Writer<T>>(std::move(impl));
}

// ---------------------------------------------------------------- reader

template <typename T>
struct Reader<T>::Impl : public dds::DataReaderListener {
  dds::Subscriber* subscriber = nullptr;
  dds::DataReader* reader = nullptr;
  Notifier* notifier = nullptr;
  Ordering ordering = Ordering::kAny;
  size_t capacity = 1024;
  mutable std::mutex mutex;
  std::deque<std::pair<T, std::chrono::steady_clock::time_point>> queue;
  ReaderCounters counters;
  StepGate gate;
  std::atomic<int> matched{0};
  std::atomic<int> alive{0}, not_alive{0};

  void on_data_available(dds::DataReader* r) override {
    T sample;
    dds::SampleInfo info;
    bool any = false;
    while (r->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(mutex);
      ++counters.received;
      switch (admit(sample, ordering, &gate)) {
        case Verdict::kAccepted: break;
        case Verdict::kNonFinite: ++counters.dropped_non_finite; continue;
        case Verdict::kOutOfRange: ++counters.dropped_out_of_range; continue;
        case Verdict::kOutOfOrder: ++counters.dropped_out_of_order; continue;
      }
      if (queue.size() >= capacity) {
        queue.pop_front();
        ++counters.dropped_overflow;
      }
      queue.emplace_back(sample, std::chrono::steady_clock::now());
      ++counters.accepted;
      any = true;
    }
    if (any && notifier != nullptr) notifier->notifyData();
  }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& st) override {
    matched = st.current_count;
    if (notifier != nullptr) notifier->notify();
  }
  void on_sample_lost(dds::DataReader*, const dds::SampleLostStatus& st) override {
    std::lock_guard<std::mutex> lock(mutex);
    counters.lost = st.total_count;
  }
  void on_liveliness_changed(dds::DataReader*, const eprosima::fastrtps::LivelinessChangedStatus& st) override {
    std::lock_guard<std::mutex> lock(mutex);
    if (st.not_alive_count_change > 0) counters.liveliness_lost += st.not_alive_count_change;
    alive = st.alive_count;
    not_alive = st.not_alive_count;
    if (notifier != nullptr) notifier->notify();
  }
};

template <typename T>
Reader<T>::Reader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

template <typename T>
Reader<T>::~Reader() {
  if (impl_ && impl_->reader != nullptr) {
    impl_->reader->set_listener(nullptr);
    impl_->subscriber->delete_datareader(impl_->reader);
  }
}

template <typename T>
bool Reader<T>::take(T* out, std::chrono::steady_clock::time_point* arrived) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (impl_->queue.empty()) return false;
  *out = std::move(impl_->queue.front().first);
  if (arrived != nullptr) *arrived = impl_->queue.front().second;
  impl_->queue.pop_front();
  return true;
}

template <typename T>
size_t Reader<T>::queued() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->queue.size();
}

template <typename T>
void Reader<T>::clear() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->queue.clear();
}

template <typename T>
int Reader<T>::matchedWriters() const {
  return impl_->matched.load();
}

template <typename T>
bool Reader<T>::hasLiveWriter() const {
  if (impl_->matched.load() <= 0) return false;
  return impl_->alive.load() > 0 || impl_->not_alive.load() == 0;
}

template <typename T>
ReaderCounters Reader<T>::counters() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->counters;
}

template <typename T>
void Reader<T>::resetOrdering() {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->gate.have_last = false;
}

template <typename T>
std::unique_ptr<Reader<T>> Participant::reader(const std::string& topic_name, const std::string& qos_profile,
                                               Notifier* notifier, Ordering ordering, size_t queue) {
  auto impl = std::make_unique<typename Reader<T>::Impl>();
  impl->subscriber = impl_->subscriber;
  impl->notifier = notifier;
  impl->ordering = ordering;
  impl->capacity = queue;
  dds::Topic* t = impl_->topicFor<T>(topic_name);
  auto* raw = impl.get();
  impl->reader = impl_->subscriber->create_datareader_with_profile(t, qos_profile, raw, dds::StatusMask::all());
  if (impl->reader == nullptr) {
    throw TransportError("cannot create a reader on " + topic_name + " with QoS profile '" + qos_profile + "'");
  }
  return std::make_unique<Reader<T>>(std::move(impl));
}

template <typename T>
Verdict admit(const T& sample, Ordering ordering, StepGate* gate) {
  if (!allFinite(sample)) return Verdict::kNonFinite;
  if (ordering == Ordering::kStrictStep) {
    if (sample.step() < 0 || (gate->have_last && sample.step() > gate->last_step + kMaxStepJump)) return Verdict::kOutOfRange;
    if (gate->have_last && sample.step() <= gate->last_step) return Verdict::kOutOfOrder;
    gate->have_last = true;
    gate->last_step = sample.step();
  }
  return Verdict::kAccepted;
}

#define HOLDFAST_INSTANTIATE(T)                                                                                 \
  template Verdict admit<T>(const T&, Ordering, StepGate*);                                                     \
  template class Writer<T>;                                                                                     \
  template class Reader<T>;                                                                                     \
  template std::unique_ptr<Writer<T>> Participant::writer<T>(const std::string&, const std::string&);            \
  template std::unique_ptr<Reader<T>> Participant::reader<T>(const std::string&, const std::string&, Notifier*, \
                                                             Ordering, size_t);
HOLDFAST_INSTANTIATE(VehicleState)
HOLDFAST_INSTANTIATE(Disturbance)
HOLDFAST_INSTANTIATE(Setpoint)
HOLDFAST_INSTANTIATE(ThrustCommand)
HOLDFAST_INSTANTIATE(ActuatorCommand)
HOLDFAST_INSTANTIATE(ControllerStatus)
HOLDFAST_INSTANTIATE(AllocatorStatus)
HOLDFAST_INSTANTIATE(Imu)
HOLDFAST_INSTANTIATE(Attitude)
HOLDFAST_INSTANTIATE(Depth)
HOLDFAST_INSTANTIATE(Dvl)
HOLDFAST_INSTANTIATE(PositionFix)
HOLDFAST_INSTANTIATE(SensorSync)
HOLDFAST_INSTANTIATE(NavigationState)
HOLDFAST_INSTANTIATE(OperatorCommand)
HOLDFAST_INSTANTIATE(Event)
HOLDFAST_INSTANTIATE(VehicleHealth)
HOLDFAST_INSTANTIATE(LinkControllerStatus)
HOLDFAST_INSTANTIATE(LinkAllocatorStatus)
#undef HOLDFAST_INSTANTIATE

}  // namespace holdfast::transport
