#include "common/telemetry/schema.h"

#include <google/protobuf/descriptor.pb.h>

#include <set>

#include "common/transport/transport.h"
#include "idl/log_meta.pb.h"
#include "idl/telemetry.pb.h"

namespace holdfast::telemetry {

namespace pb = google::protobuf;

namespace {

void addFile(const pb::FileDescriptor* f, std::set<std::string>* seen, pb::FileDescriptorSet* set) {
  if (!seen->insert(f->name()).second) return;
  for (int i = 0; i < f->dependency_count(); ++i) addFile(f->dependency(i), seen, set);
  f->CopyTo(set->add_file());
}

}  // namespace

std::string schemaBytes() {
  pb::FileDescriptorSet set;
  std::set<std::string> seen;
  addFile(VehicleState::descriptor()->file(), &seen, &set);
  addFile(RunInfo::descriptor()->file(), &seen, &set);
  return set.SerializeAsString();
}

void quietProtobufLogs() { pb::SetLogHandler(nullptr); }

const std::map<std::string, std::string>& channelTypes() {
  namespace t = transport::topic;
  static const std::map<std::string, std::string> types = {
      {t::kVehicleState, VehicleState::descriptor()->full_name()},
      {t::kVehicleStateTelemetry, VehicleState::descriptor()->full_name()},
      {t::kDisturbance, Disturbance::descriptor()->full_name()},
      {t::kSetpoint, Setpoint::descriptor()->full_name()},
      {t::kThrustCommand, ThrustCommand::descriptor()->full_name()},
      {t::kActuatorCommand, ActuatorCommand::descriptor()->full_name()},
      {t::kControllerStatus, ControllerStatus::descriptor()->full_name()},
      {t::kAllocatorStatus, AllocatorStatus::descriptor()->full_name()},
      {t::kNavigationState, NavigationState::descriptor()->full_name()},
      {t::kImu, Imu::descriptor()->full_name()},
      {t::kAttitude, Attitude::descriptor()->full_name()},
      {t::kDepth, Depth::descriptor()->full_name()},
      {t::kDvl, Dvl::descriptor()->full_name()},
      {t::kPositionFix, PositionFix::descriptor()->full_name()},
      {t::kSensorSync, SensorSync::descriptor()->full_name()},
      {t::kOperatorCommand, OperatorCommand::descriptor()->full_name()},
      {t::kEvent, Event::descriptor()->full_name()},
      {t::kVehicleHealth, VehicleHealth::descriptor()->full_name()},
      {t::kControllerStatusLink, LinkControllerStatus::descriptor()->full_name()},
      {t::kAllocatorStatusLink, LinkAllocatorStatus::descriptor()->full_name()},
      {kRunChannel, RunInfo::descriptor()->full_name()},
      {kLoggerChannel, LoggerStats::descriptor()->full_name()},
  };
  return types;
}

Decoder::Decoder() : types_(channelTypes()) {}
Decoder::~Decoder() = default;

bool Decoder::useSchema(const std::string& bytes, std::string* why) {
  pb::FileDescriptorSet set;
  if (!set.ParseFromString(bytes)) {
    *why = "the schema event is not a FileDescriptorSet";
    return false;
  }
  auto pool = std::make_unique<pb::DescriptorPool>();
  for (const auto& f : set.file()) {
    if (pool->BuildFile(f) == nullptr) {
      *why = "the schema's file " + f.name() + " does not build";
      return false;
    }
  }
  pool_ = std::move(pool);
  factory_ = std::make_unique<pb::DynamicMessageFactory>(pool_.get());
  return true;
}

std::string Decoder::typeOf(const std::string& channel) const {
  const auto it = types_.find(channel);
  return it == types_.end() ? std::string() : it->second;
}

std::unique_ptr<pb::Message> Decoder::decode(const std::string& channel, const std::string& data) const {
  const std::string type = typeOf(channel);
  if (type.empty()) return nullptr;
  const pb::Descriptor* d = pool_ ? pool_->FindMessageTypeByName(type)
                                  : pb::DescriptorPool::generated_pool()->FindMessageTypeByName(type);
  if (d == nullptr) return nullptr;
  const pb::Message* prototype =
      pool_ ? factory_->GetPrototype(d) : pb::MessageFactory::generated_factory()->GetPrototype(d);
  if (prototype == nullptr) return nullptr;
  std::unique_ptr<pb::Message> m(prototype->New());
  if (!m->ParseFromString(data)) return nullptr;
  return m;
}

}  // namespace holdfast::telemetry
