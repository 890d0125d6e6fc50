// holdfast_bench_bus: the bare bus (issue #14, part 1). The SIL's processes
// with their compute taken out: the same participants, topics, types, QoS
// profiles (deploy/dds/qos.xml, sil.xml), fan-out and per-step messages as a
// `holdfast sil` run with realistic sensors, each role answering the sample
// that triggers it at once. It is the floor Holdfast's own bus is measured
// against (tools/bench_sil.py): what Fast DDS costs through these hops on this
// machine, with nothing of Holdfast's in between.
//
// It is written directly against the Fast DDS API (the one place besides
// common/transport that is), and as fast as that API allows: every answer is
// written from the reader listener's own callback, on the thread that
// received the trigger, with no wake of another thread in between (Holdfast's
// services hand a sample from the listener to their main loop: one more
// thread hop per process, measured by the difference).
//
// usage: holdfast_bench_bus ROLE DOMAIN PROFILE_XML MODE STEPS
//   ROLE  plant | disturbance | navigator | controller | allocator | logger | recorder
//   MODE  lockstep (each step waits for its answers) | realtime (the plant at 50 Hz)
// Every role prints READY once its endpoints have matched; the plant then
// waits for a line on stdin, runs STEPS steps and prints one JSON line. The
// others run until SIGINT or SIGTERM and then print their JSON line: the
// latency of the hop into them (the sender's steady clock travels in
// sim_time_s; CLOCK_MONOTONIC is one clock for every process on the machine).
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "common/transport/checked_type.h"
#include "common/transport/transport.h"
#include "idl/ActuatorCommandPubSubTypes.h"
#include "idl/AllocatorStatusPubSubTypes.h"
#include "idl/AttitudePubSubTypes.h"
#include "idl/ControllerStatusPubSubTypes.h"
#include "idl/DepthPubSubTypes.h"
#include "idl/DisturbancePubSubTypes.h"
#include "idl/DvlPubSubTypes.h"
#include "idl/ImuPubSubTypes.h"
#include "idl/NavigationStatePubSubTypes.h"
#include "idl/PositionFixPubSubTypes.h"
#include "idl/SensorSyncPubSubTypes.h"
#include "idl/ThrustCommandPubSubTypes.h"
#include "idl/VehicleHealthPubSubTypes.h"
#include "idl/VehicleStatePubSubTypes.h"

namespace fdds = eprosima::fastdds::dds;
namespace t = holdfast::transport::topic;
using namespace holdfast::msg;

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// Latencies of one hop, in µs.
struct Hop {
  std::string name;
  std::vector<double> us;
  void add(double sent) { us.push_back((now() - sent) * 1e6); }
  std::string json() {
    std::sort(us.begin(), us.end());
    const auto q = [&](double p) { return us.empty() ? 0.0 : us[std::min(us.size() - 1, static_cast<size_t>(p * us.size()))]; };
    // The mean too: Holdfast's stage segments are means (they add up), so a
    // hop is set against the bare bus's mean for the same hop.
    double sum = 0.0;
    for (double v : us) sum += v;
    const double mean = us.empty() ? 0.0 : sum / static_cast<double>(us.size());
    char b[256];
    std::snprintf(b, sizeof b, "\"%s\": {\"n\": %zu, \"p50_us\": %.1f, \"p99_us\": %.1f, \"mean_us\": %.1f}", name.c_str(),
                  us.size(), q(0.5), q(0.99), mean);
    return b;
  }
};

template <typename T>
class Listener : public fdds::DataReaderListener {
 public:
  explicit Listener(std::function<void(const T&)> on) : on_(std::move(on)) {}
  void on_data_available(fdds::DataReader* r) override {
    T s;
    fdds::SampleInfo info;
    while (r->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) on_(s);
    }
  }

 private:
  std::function<void(const T&)> on_;
};

class Bus {
 public:
  Bus(int domain, const std::string& profiles) {
    auto* f = fdds::DomainParticipantFactory::get_instance();
    const auto qos = std::filesystem::path(profiles).parent_path() / "qos.xml";
    if (f->load_XML_profiles_file(qos.string()) != ReturnCode_t::RETCODE_OK ||
        f->load_XML_profiles_file(profiles) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("cannot load " + profiles + " and " + qos.string());
    }
    p_ = f->create_participant_with_profile(domain, "holdfast_participant");
    if (p_ == nullptr) throw std::runtime_error("cannot create a participant");
    pub_ = p_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    sub_ = p_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  }
  // As Holdfast's writers do (common/transport, Writer's destructor): the
  // readers acknowledge the last samples first, for Fast DDS 2.9.1 spins
  // for ever deleting a reliable writer whose periodic heartbeat is still
  // running (seen here: the plant at 100 % CPU after its last step, one
  // bare-bus run in two, once the lockstep history was 1024 deep).
  ~Bus() {
    if (pub_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2.0)) != ReturnCode_t::RETCODE_OK) {
      std::fprintf(stderr, "holdfast_bench_bus: the readers did not acknowledge the last samples within 2 s\n");
      std::fflush(stdout);
      std::fflush(stderr);
      std::_Exit(1);
    }
    p_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(p_);
  }
  // A writer that READY waits for until `readers` readers have matched.
  template <typename PS>
  fdds::DataWriter* writer(const char* topic, const std::string& profile, int readers) {
    fdds::DataWriter* w = pub_->create_datawriter_with_profile(topicFor<PS>(topic), profile);
    if (w == nullptr) throw std::runtime_error(std::string("cannot create a writer on ") + topic + " (" + profile + ")");
    writers_.emplace_back(w, readers);
    return w;
  }
  template <typename PS, typename T>
  void reader(const char* topic, const std::string& profile, std::function<void(const T&)> on) {
    auto l = std::make_unique<Listener<T>>(std::move(on));
    fdds::DataReader* r = sub_->create_datareader_with_profile(topicFor<PS>(topic), profile, l.get(), fdds::StatusMask::data_available());
    if (r == nullptr) throw std::runtime_error(std::string("cannot create a reader on ") + topic + " (" + profile + ")");
    listeners_.push_back(std::move(l));
    readers_.push_back(r);
  }
  bool matched() const {
    for (const auto& [w, n] : writers_) {
      fdds::PublicationMatchedStatus st;
      w->get_publication_matched_status(st);
      if (st.current_count < n) return false;
    }
    for (fdds::DataReader* r : readers_) {
      fdds::SubscriptionMatchedStatus st;
      r->get_subscription_matched_status(st);
      if (st.current_count < 1) return false;
    }
    return true;
  }

 private:
  template <typename PS>
  fdds::Topic* topicFor(const char* name) {
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    fdds::TypeSupport type(new holdfast::transport::CheckedType<PS>());
    type.register_type(p_);
    fdds::Topic* topic = p_->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    topics_[name] = topic;
    return topic;
  }
  fdds::DomainParticipant* p_ = nullptr;
  fdds::Publisher* pub_ = nullptr;
  fdds::Subscriber* sub_ = nullptr;
  std::map<std::string, fdds::Topic*> topics_;
  std::vector<std::pair<fdds::DataWriter*, int>> writers_;
  std::vector<fdds::DataReader*> readers_;
  std::vector<std::unique_ptr<fdds::DataReaderListener>> listeners_;
};

template <typename T>
void send(fdds::DataWriter* w, T* s, long long step) {
  s->step(step);
  s->sim_time_s(now());
  w->write(s);
}

struct Profiles {
  std::string control, status, logger, logger_status;
  explicit Profiles(bool realtime)
      : control(realtime ? "realtime" : "lockstep"),
        status(realtime ? "status_realtime" : "lockstep"),
        logger(realtime ? "logger_realtime" : "logger"),
        logger_status(realtime ? "logger_status_realtime" : "logger") {}
};

// Which sensor samples a step carries, as in a realistic-sensor sil run
// (per 50 Hz step: imu 4, attitude 1, depth 0.4, dvl 1/6, position fix 1/50).
struct SensorPlan {
  static int imu(long long) { return 4; }
  static bool depth(long long k) { return (k * 2) % 5 < 2; }
  static bool dvl(long long k) { return k % 6 == 0; }
  static bool fix(long long k) { return k % 50 == 0; }
};

int runPlant(Bus& bus, const Profiles& q, bool realtime, long long steps) {
  std::mutex m;
  std::condition_variable cv;
  long long act_step = -1, dist_step = -1, next = 0;
  std::vector<double> sent(static_cast<size_t>(steps), 0.0);
  std::vector<double> latency_us;
  Hop act_hop{"allocator->plant", {}}, dist_hop{"disturbance->plant", {}};
  auto* state_w = bus.writer<VehicleStatePubSubType>(t::kVehicleState, q.control, 3);
  auto* health_w = bus.writer<VehicleHealthPubSubType>(t::kVehicleHealth, q.control, 2);
  auto* imu_w = bus.writer<ImuPubSubType>(t::kImu, "sensors", 2);
  auto* att_w = bus.writer<AttitudePubSubType>(t::kAttitude, "sensors", 2);
  auto* depth_w = bus.writer<DepthPubSubType>(t::kDepth, "sensors", 2);
  auto* dvl_w = bus.writer<DvlPubSubType>(t::kDvl, "sensors", 2);
  auto* fix_w = bus.writer<PositionFixPubSubType>(t::kPositionFix, "sensors", 2);
  auto* sync_w = bus.writer<SensorSyncPubSubType>(t::kSensorSync, q.control, 2);
  auto* tele_w = bus.writer<VehicleStatePubSubType>(t::kVehicleStateTelemetry, "telemetry", 1);
  VehicleState vs;
  VehicleHealth vh;
  vh.battery_v(16.0);
  Imu imu;
  Attitude att;
  Depth depth;
  Dvl dvl;
  PositionFix fix;
  SensorSync sync;
  // One step's samples in holdfast-plant's order (services/plant/
  // plant_node.cpp): the step's stamp (the latency starts there), the
  // sensors, the sync marker, then the health, the state and telemetry at
  // 10 Hz. Called with m held.
  const auto publish = [&](long long k) {
    sent[static_cast<size_t>(k)] = now();
    for (int i = 0; i < SensorPlan::imu(k); ++i) send(imu_w, &imu, k);
    send(att_w, &att, k);
    if (SensorPlan::depth(k)) send(depth_w, &depth, k);
    if (SensorPlan::dvl(k)) send(dvl_w, &dvl, k);
    if (SensorPlan::fix(k)) send(fix_w, &fix, k);
    send(sync_w, &sync, k);
    send(health_w, &vh, k);
    send(state_w, &vs, k);
    if (k % 5 == 0) send(tele_w, &vs, k);
  };
  // Lockstep: the next step goes out from the callback that completes this
  // one, on the thread that received it (no wake of the main thread).
  const auto advance = [&] {
    if (!realtime && next > 0 && next < steps && act_step >= next - 1 && dist_step >= next - 1) publish(next++);
    cv.notify_all();
  };
  bus.reader<ActuatorCommandPubSubType, ActuatorCommand>(t::kActuatorCommand, q.control, [&](const ActuatorCommand& s) {
    std::lock_guard<std::mutex> l(m);
    act_hop.add(s.sim_time_s());
    if (s.step() >= 0 && s.step() < steps && sent[static_cast<size_t>(s.step())] > 0) {
      latency_us.push_back((now() - sent[static_cast<size_t>(s.step())]) * 1e6);
    }
    act_step = std::max<long long>(act_step, s.step());
    advance();
  });
  bus.reader<DisturbancePubSubType, Disturbance>(t::kDisturbance, q.control, [&](const Disturbance& s) {
    std::lock_guard<std::mutex> l(m);
    dist_hop.add(s.sim_time_s());
    dist_step = std::max<long long>(dist_step, s.step());
    advance();
  });
  while (!bus.matched() && !g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::seconds(1));  // both sides of every match (flood_main.cpp)
  std::printf("READY plant\n");
  std::fflush(stdout);
  std::string go;
  std::getline(std::cin, go);
  const auto t0 = std::chrono::steady_clock::now();
  if (realtime) {
    for (long long k = 0; k < steps && !g_stop; ++k) {
      std::this_thread::sleep_until(t0 + k * std::chrono::milliseconds(20));
      std::lock_guard<std::mutex> l(m);
      publish(k);
      next = k + 1;
    }
  } else {
    std::unique_lock<std::mutex> l(m);
    publish(next++);
    if (!cv.wait_for(l, std::chrono::seconds(60 + steps / 100),
                     [&] { return (act_step >= steps - 1 && dist_step >= steps - 1) || g_stop; })) {
      std::fprintf(stderr, "holdfast_bench_bus: stalled at step %lld (actuator %lld, disturbance %lld)\n", next - 1, act_step, dist_step);
      return 1;
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (realtime) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::lock_guard<std::mutex> l(m);
  const long long k = next;
  const long long unanswered = k - static_cast<long long>(latency_us.size());
  Hop lat{"state->actuator", latency_us};
  std::printf("{\"role\": \"plant\", \"mode\": \"%s\", \"steps\": %lld, \"wall_s\": %.4f, \"step_us\": %.2f, \"realtime_factor\": %.3f, "
              "\"unanswered\": %lld, %s, %s, %s}\n",
              realtime ? "realtime" : "lockstep", k, wall, wall / static_cast<double>(k) * 1e6, static_cast<double>(k) * 0.02 / wall,
              unanswered, lat.json().c_str(), act_hop.json().c_str(), dist_hop.json().c_str());
  return 0;
}

// Waits for SIGINT/SIGTERM after READY, then prints the role's hops.
int serve(Bus& bus, const std::string& role, std::mutex* m, std::vector<Hop*> hops) {
  while (!bus.matched() && !g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::printf("READY %s\n", role.c_str());
  std::fflush(stdout);
  while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::lock_guard<std::mutex> l(*m);
  std::string out = "{\"role\": \"" + role + "\"";
  for (Hop* h : hops) out += ", " + h->json();
  std::printf("%s}\n", out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 6) {
    std::fprintf(stderr, "usage: holdfast_bench_bus ROLE DOMAIN PROFILE_XML lockstep|realtime STEPS\n");
    return 2;
  }
  const std::string role = argv[1], mode = argv[4];
  const int domain = std::atoi(argv[2]);
  const long long steps = std::atoll(argv[5]);
  if ((mode != "lockstep" && mode != "realtime") || steps < 1 || steps > 1000000 || domain < 0 || domain > 232) {
    std::fprintf(stderr, "holdfast_bench_bus: MODE lockstep|realtime, STEPS 1..1000000, DOMAIN 0..232\n");
    return 2;
  }
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  const bool realtime = mode == "realtime";
  const Profiles q(realtime);
  try {
    Bus bus(domain, argv[3]);
    std::mutex m;
    if (role == "plant") return runPlant(bus, q, realtime, steps);
    if (role == "disturbance") {
      Hop in{"plant->disturbance", {}};
      auto* w = bus.writer<DisturbancePubSubType>(t::kDisturbance, q.control, 3);
      Disturbance d;
      bus.reader<VehicleStatePubSubType, VehicleState>(t::kVehicleState, q.control, [&](const VehicleState& s) {
        std::lock_guard<std::mutex> l(m);
        in.add(s.sim_time_s());
        send(w, &d, s.step());
      });
      return serve(bus, role, &m, {&in});
    }
    if (role == "navigator") {
      Hop in{"plant->navigator", {}};
      auto* w = bus.writer<NavigationStatePubSubType>(t::kNavigationState, q.control, 4);
      NavigationState n;
      const std::function<void(const Imu&)> none_imu = [](const Imu&) {};
      bus.reader<ImuPubSubType, Imu>(t::kImu, "sensors", none_imu);
      bus.reader<AttitudePubSubType, Attitude>(t::kAttitude, "sensors", [](const Attitude&) {});
      bus.reader<DepthPubSubType, Depth>(t::kDepth, "sensors", [](const Depth&) {});
      bus.reader<DvlPubSubType, Dvl>(t::kDvl, "sensors", [](const Dvl&) {});
      bus.reader<PositionFixPubSubType, PositionFix>(t::kPositionFix, "sensors", [](const PositionFix&) {});
      bus.reader<SensorSyncPubSubType, SensorSync>(t::kSensorSync, q.control, [&](const SensorSync& s) {
        std::lock_guard<std::mutex> l(m);
        in.add(s.sim_time_s());
        send(w, &n, s.step());
      });
      return serve(bus, role, &m, {&in});
    }
    if (role == "controller") {
      // Answers state k once it has step k-1's actuator command and
      // allocator status, as Holdfast's lockstep controller does.
      Hop in{"navigator->controller", {}};
      auto* cmd_w = bus.writer<ThrustCommandPubSubType>(t::kThrustCommand, q.control, 3);
      auto* status_w = bus.writer<ControllerStatusPubSubType>(t::kControllerStatus, q.status, 2);
      ThrustCommand tc;
      tc.thruster_count(6);
      ControllerStatus cs;
      cs.warm_start().assign(30, 0.0);  // the size of a nominal LBMPC status
      long long nav = -1, act = -1, alloc = -1, answered = -1;
      const auto maybe_answer = [&] {
        if (nav > answered && (realtime || (act >= nav - 1 && alloc >= nav - 1))) {
          answered = nav;
          send(cmd_w, &tc, nav);
          send(status_w, &cs, nav);
        }
      };
      bus.reader<NavigationStatePubSubType, NavigationState>(t::kNavigationState, q.control, [&](const NavigationState& s) {
        std::lock_guard<std::mutex> l(m);
        in.add(s.sim_time_s());
        nav = std::max<long long>(nav, s.step());
        maybe_answer();
      });
      bus.reader<ActuatorCommandPubSubType, ActuatorCommand>(t::kActuatorCommand, q.control, [&](const ActuatorCommand& s) {
        std::lock_guard<std::mutex> l(m);
        act = std::max<long long>(act, s.step());
        maybe_answer();
      });
      bus.reader<AllocatorStatusPubSubType, AllocatorStatus>(t::kAllocatorStatus, q.status, [&](const AllocatorStatus& s) {
        std::lock_guard<std::mutex> l(m);
        alloc = std::max<long long>(alloc, s.step());
        maybe_answer();
      });
      bus.reader<VehicleHealthPubSubType, VehicleHealth>(t::kVehicleHealth, q.control, [](const VehicleHealth&) {});
      return serve(bus, role, &m, {&in});
    }
    if (role == "allocator") {
      Hop in{"controller->allocator", {}};
      auto* act_w = bus.writer<ActuatorCommandPubSubType>(t::kActuatorCommand, q.control, 4);
      auto* status_w = bus.writer<AllocatorStatusPubSubType>(t::kAllocatorStatus, q.status, 3);
      ActuatorCommand ac;
      ac.thruster_count(6);
      AllocatorStatus as;
      bus.reader<ThrustCommandPubSubType, ThrustCommand>(t::kThrustCommand, q.control, [&](const ThrustCommand& s) {
        std::lock_guard<std::mutex> l(m);
        in.add(s.sim_time_s());
        send(act_w, &ac, s.step());
        send(status_w, &as, s.step());
      });
      bus.reader<NavigationStatePubSubType, NavigationState>(t::kNavigationState, q.control, [](const NavigationState&) {});
      return serve(bus, role, &m, {&in});
    }
    if (role == "logger" || role == "recorder") {
      // Every topic (the logger) or the per-step records (the supervisor's
      // recorder), taken and dropped.
      const bool logger = role == "logger";
      const std::string data = logger ? q.logger : (realtime ? "realtime" : "logger");
      const std::string status = logger ? q.logger_status : "logger";  // as services/cli/recorder.cpp
      bus.reader<VehicleStatePubSubType, VehicleState>(t::kVehicleState, data, [](const VehicleState&) {});
      bus.reader<DisturbancePubSubType, Disturbance>(t::kDisturbance, data, [](const Disturbance&) {});
      bus.reader<ThrustCommandPubSubType, ThrustCommand>(t::kThrustCommand, data, [](const ThrustCommand&) {});
      bus.reader<ActuatorCommandPubSubType, ActuatorCommand>(t::kActuatorCommand, data, [](const ActuatorCommand&) {});
      bus.reader<NavigationStatePubSubType, NavigationState>(t::kNavigationState, data, [](const NavigationState&) {});
      bus.reader<ControllerStatusPubSubType, ControllerStatus>(t::kControllerStatus, status, [](const ControllerStatus&) {});
      bus.reader<AllocatorStatusPubSubType, AllocatorStatus>(t::kAllocatorStatus, status, [](const AllocatorStatus&) {});
      if (logger) {
        bus.reader<ImuPubSubType, Imu>(t::kImu, data, [](const Imu&) {});
        bus.reader<AttitudePubSubType, Attitude>(t::kAttitude, data, [](const Attitude&) {});
        bus.reader<DepthPubSubType, Depth>(t::kDepth, data, [](const Depth&) {});
        bus.reader<DvlPubSubType, Dvl>(t::kDvl, data, [](const Dvl&) {});
        bus.reader<PositionFixPubSubType, PositionFix>(t::kPositionFix, data, [](const PositionFix&) {});
        bus.reader<SensorSyncPubSubType, SensorSync>(t::kSensorSync, data, [](const SensorSync&) {});
        bus.reader<VehicleHealthPubSubType, VehicleHealth>(t::kVehicleHealth, data, [](const VehicleHealth&) {});
        bus.reader<VehicleStatePubSubType, VehicleState>(t::kVehicleStateTelemetry, "link", [](const VehicleState&) {});
      }
      return serve(bus, role, &m, {});
    }
    std::fprintf(stderr, "holdfast_bench_bus: unknown role '%s'\n", role.c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "holdfast_bench_bus %s: %s\n", role.c_str(), e.what());
    return 1;
  }
}
