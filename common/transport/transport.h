// The only part of Holdfast that talks to Fast DDS. Services see
// participants, typed writers and readers and a notifier; QoS comes from XML
// profiles in deploy/dds/, loaded by name. Every sample a reader accepts has
// only finite numbers and, if the reader asks for it, a step newer than the
// last one it accepted; anything else is dropped and counted, never acted on.
//
// T is one of the generated topic types (idl/*.idl): holdfast::msg::VehicleState,
// Disturbance, Setpoint, ThrustCommand, ActuatorCommand, ControllerStatus,
// AllocatorStatus, Imu, Attitude, Depth, Dvl, PositionFix, SensorSync,
// NavigationState.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace holdfast::transport {

class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Topic names, ROS 2 style (rt/ prefix; types are holdfast::msg::dds_::X_).
namespace topic {
inline constexpr const char* kVehicleState = "rt/holdfast/vehicle_state";
inline constexpr const char* kVehicleStateTelemetry = "rt/holdfast/vehicle_state_telemetry";  // decimated, for the topside
inline constexpr const char* kDisturbance = "rt/holdfast/disturbance";
inline constexpr const char* kSetpoint = "rt/holdfast/setpoint";
inline constexpr const char* kThrustCommand = "rt/holdfast/thrust_command";
inline constexpr const char* kActuatorCommand = "rt/holdfast/actuator_command";
inline constexpr const char* kControllerStatus = "rt/holdfast/controller_status";
inline constexpr const char* kAllocatorStatus = "rt/holdfast/allocator_status";
// Issue #11: the sensors, the lockstep sync marker, and the estimate.
inline constexpr const char* kImu = "rt/holdfast/imu";
inline constexpr const char* kAttitude = "rt/holdfast/attitude";
inline constexpr const char* kDepth = "rt/holdfast/depth";
inline constexpr const char* kDvl = "rt/holdfast/dvl";
inline constexpr const char* kPositionFix = "rt/holdfast/position_fix";
inline constexpr const char* kSensorSync = "rt/holdfast/sensor_sync";
inline constexpr const char* kNavigationState = "rt/holdfast/navigation_state";
// Issue #12 (docs/operations.md).
inline constexpr const char* kOperatorCommand = "rt/holdfast/operator_command";
inline constexpr const char* kEvent = "rt/holdfast/event";
inline constexpr const char* kVehicleHealth = "rt/holdfast/vehicle_health";
// Issue #13: the status topics sized for a thin link to the topside.
inline constexpr const char* kControllerStatusLink = "rt/holdfast/controller_status_link";
inline constexpr const char* kAllocatorStatusLink = "rt/holdfast/allocator_status_link";
}  // namespace topic

// Wakes a service's loop when any of its readers has a sample.
class Notifier {
 public:
  void notify();
  // A reader has a sample: notify(), unless data wake-ups are off.
  void notifyData();
  // Off: a sample does not wake the loop, which then drains on its own
  // period (the logger: one wake per 20 ms instead of one per sample; a
  // match or a liveliness change still wakes it). Issue #14.
  void setDataWakeups(bool on) { data_wakeups_ = on; }
  // Returns true if notified (or already pending) before the deadline.
  bool waitUntil(std::chrono::steady_clock::time_point deadline);

  // Inline: a sample runs `body` on the thread that delivered it (Fast DDS's
  // receive thread, in the reader's listener) instead of waking the loop, as
  // the bare bus answers: one thread hand-off less per step (issue #14). The
  // body runs under one lock, whichever thread calls it, never two at once;
  // a sample that arrives while it runs makes it run once more. It must not
  // wait for a sample (it may be on the only thread that delivers it).
  // An empty body turns it off, after a body that is running has finished:
  // call that before the body's state goes out of scope.
  void setInline(std::function<void()> body);
  // The loop's own turn (after a timeout or a match): runs the body now, and
  // rethrows here what a body threw on a receive thread.
  void runInlineFromLoop();

 private:
  void runInline();
  std::mutex m_;
  std::condition_variable cv_;
  bool pending_ = false;
  std::atomic<bool> data_wakeups_{true};
  std::mutex body_m_;
  std::function<void()> body_;
  std::atomic<bool> inline_{false};
  std::atomic<bool> again_{false};
  std::exception_ptr failed_;  // under body_m_
};

struct ReaderCounters {
  long long received = 0;              // samples that arrived
  long long accepted = 0;              // handed to the service
  long long dropped_non_finite = 0;    // a NaN or an infinity in a field
  long long dropped_out_of_order = 0;  // step not newer than the last accepted
  long long dropped_out_of_range = 0;  // negative step, or too far ahead of the last accepted
  long long dropped_overflow = 0;      // the service did not keep up (queue full)
  long long lost = 0;                  // DDS reported the sample lost
  long long liveliness_lost = 0;       // a matched writer stopped asserting liveliness
  long long dropped() const {
    return dropped_non_finite + dropped_out_of_order + dropped_out_of_range + dropped_overflow;
  }
};

// kStrictStep: a sample must carry a step newer than the last one accepted,
// and at most kMaxStepJump ahead of it (a forged far-future step would
// otherwise make every genuine sample after it look old).
enum class Ordering { kAny, kStrictStep };
inline constexpr long long kMaxStepJump = 3000;  // 60 s at 50 Hz

struct ParticipantOptions {
  int domain = 0;
  std::string name = "holdfast";
  std::string profiles_file;                  // deploy/dds/sil.xml, vehicle.xml, topside.xml
  std::string participant_profile = "holdfast_participant";
  std::string security_dir;                   // DDS Security (deploy/security/make-pki); empty: none
  // Split deployment: unicast initial peers (IPv4; the other computer, and
  // 127.0.0.1 for this one) and the UDPv4 interface allow-list (IPv4
  // addresses of this computer's interfaces). Empty: from the environment,
  // HOLDFAST_DDS_PEERS and HOLDFAST_DDS_INTERFACES (comma-separated), else
  // the profile's own.
  std::vector<std::string> peers;
  std::vector<std::string> interfaces;
  bool log_warnings = true;                   // Fast DDS warnings on stderr (errors always)
  // A writer that goes (its service exits) first waits for its reliable
  // readers to acknowledge what it wrote, so that a logger a little behind
  // still gets the last samples; all the writers of a participant share
  // this much waiting in all (a reader that died is only waited for once).
  double exit_flush_s = 2.0;
};

template <typename T>
class Writer {
 public:
  // Waits for acknowledgments first (ParticipantOptions::exit_flush_s); a
  // writer still not acknowledged then is left undeleted (writersAbandoned).
  ~Writer();
  bool write(const T& sample);
  int matchedReaders() const;
  // Reliable writers: true once every matched reader acknowledged every
  // sample written (false on timeout).
  bool waitForAcknowledgments(double timeout_s);
  long long written() const { return written_; }
  struct Impl;
  explicit Writer(std::unique_ptr<Impl> impl);

 private:
  std::unique_ptr<Impl> impl_;
  long long written_ = 0;
};

template <typename T>
class Reader {
 public:
  ~Reader();
  // The next accepted sample, oldest first; false when none is queued.
  // `arrived`: when the listener accepted it (steady clock).
  bool take(T* out, std::chrono::steady_clock::time_point* arrived = nullptr);
  size_t queued() const;
  // Drops everything queued (e.g. on a resynchronisation).
  void clear();
  int matchedWriters() const;
  // A matched writer that has not lost its liveliness (one that has not
  // asserted it yet counts as live). Lockstep waits use it instead of a
  // clock: a dead or frozen peer is noticed one liveliness lease after it
  // stops (deploy/dds/qos.xml), however loaded the machine.
  bool hasLiveWriter() const;
  ReaderCounters counters() const;
  // Forget the last accepted step (a publisher restarted from an earlier step).
  void resetOrdering();
  struct Impl;
  explicit Reader(std::unique_ptr<Impl> impl);

 private:
  std::unique_ptr<Impl> impl_;
};

class Participant {
 public:
  explicit Participant(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  // qos_profile: a data_writer / data_reader profile name of the XML file.
  template <typename T>
  std::unique_ptr<Writer<T>> writer(const std::string& topic_name, const std::string& qos_profile);
  template <typename T>
  std::unique_ptr<Reader<T>> reader(const std::string& topic_name, const std::string& qos_profile,
                                    Notifier* notifier, Ordering ordering, size_t queue = 1024);

  const ParticipantOptions& options() const { return options_; }
  // The names of the remote participants discovered and not yet lost
  // (sorted; a name repeats when several participants carry it).
  std::vector<std::string> discoveredParticipants() const;
  // Samples written so far through this participant's writers, by topic
  // (every writer it made, deleted ones too). The supervisor sets them
  // against the logger's counts: a sample that never reached a reader is
  // one the reader cannot count (issue #14).
  std::map<std::string, long long> writtenByTopic() const;
  struct Impl;

 private:
  ParticipantOptions options_;
  std::unique_ptr<Impl> impl_;
};

// True once a writer was left undeleted because a reader never acknowledged
// its last samples (Writer's destructor): deleting the DDS entities would
// hang, so the process must end with std::_Exit (service::guarded does).
bool writersAbandoned();

// A comma- or space-separated list from the environment variable `name`
// (HOLDFAST_DDS_PEERS, HOLDFAST_LINK_PEERS, ...); empty when unset.
std::vector<std::string> listFromEnvironment(const char* name);

// For tests and tools: the validation a reader applies.
template <typename T>
bool allFinite(const T& sample);

// What a reader does with a sample it received: accepted, or which drop
// (counted in ReaderCounters). The gate holds a strictly ordered reader's
// last accepted step. Readers call this; so do the tests and the fuzzer.
enum class Verdict { kAccepted, kNonFinite, kOutOfRange, kOutOfOrder };
struct StepGate {
  bool have_last = false;
  long long last_step = 0;
};
template <typename T>
Verdict admit(const T& sample, Ordering ordering, StepGate* gate);

}  // namespace holdfast::transport
