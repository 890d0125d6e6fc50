// A DDS sample as a reader receives it: CDR bytes deserialised by the type
// support Fast DDS uses (the first input byte picks one of the IDL types),
// then the validation every Holdfast reader applies (finite numbers; the
// step gate of a strictly ordered reader), then, for an accepted sample, the
// conversions and step assembly the logger, replay and the station apply.
#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstring>

#include "common/transport/checked_type.h"
#include "common/transport/transport.h"
#include "idl/telemetry_convert.h"
#include "services/common/step_assembler.h"
#include "tests/fuzz/target.h"

#include "idl/ActuatorCommandPubSubTypes.h"
#include "idl/AllocatorStatusPubSubTypes.h"
#include "idl/AttitudePubSubTypes.h"
#include "idl/ControllerStatusPubSubTypes.h"
#include "idl/DepthPubSubTypes.h"
#include "idl/DisturbancePubSubTypes.h"
#include "idl/DvlPubSubTypes.h"
#include "idl/EventPubSubTypes.h"
#include "idl/ImuPubSubTypes.h"
#include "idl/LinkAllocatorStatusPubSubTypes.h"
#include "idl/LinkControllerStatusPubSubTypes.h"
#include "idl/NavigationStatePubSubTypes.h"
#include "idl/OperatorCommandPubSubTypes.h"
#include "idl/PositionFixPubSubTypes.h"
#include "idl/SensorSyncPubSubTypes.h"
#include "idl/SetpointPubSubTypes.h"
#include "idl/ThrustCommandPubSubTypes.h"
#include "idl/VehicleHealthPubSubTypes.h"
#include "idl/VehicleStatePubSubTypes.h"

namespace {

using holdfast::transport::Ordering;
using holdfast::transport::StepGate;

template <typename T, typename PubSub, typename Proto>
void one(const uint8_t* data, size_t size, StepGate* gate) {
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<uint32_t>(size);
  T sample;
  holdfast::transport::CheckedType<PubSub> type;  // what the readers register
  if (!type.deserialize(&payload, &sample)) return;  // refused by the type support
  const auto verdict = holdfast::transport::admit(sample, Ordering::kStrictStep, gate);
  if (verdict != holdfast::transport::Verdict::kAccepted) return;
  Proto proto;
  holdfast::telemetry::toProto(sample, &proto);
  T back;
  (void)holdfast::telemetry::fromProto(proto, &back);
  if constexpr (requires(holdfast::service::StepAssembler& s, const T& t) { s.add(t); }) {
    holdfast::service::StepAssembler steps(6);
    steps.add(sample);
    holdfast::model::State fin;
    bool have_final = false;
    (void)steps.records(-1, holdfast::model::Vec6::Zero(), true, &fin, &have_final);
  }
}

}  // namespace

HOLDFAST_FUZZ_TARGET(sample) {
  if (size < 1) return 0;
  namespace m = holdfast::msg;
  StepGate gate;
  const uint8_t which = data[0] % 19;
  ++data;
  --size;
  switch (which) {
    case 0: one<m::VehicleState, m::VehicleStatePubSubType, holdfast::telemetry::VehicleState>(data, size, &gate); break;
    case 1: one<m::Disturbance, m::DisturbancePubSubType, holdfast::telemetry::Disturbance>(data, size, &gate); break;
    case 2: one<m::Setpoint, m::SetpointPubSubType, holdfast::telemetry::Setpoint>(data, size, &gate); break;
    case 3: one<m::ThrustCommand, m::ThrustCommandPubSubType, holdfast::telemetry::ThrustCommand>(data, size, &gate); break;
    case 4: one<m::ActuatorCommand, m::ActuatorCommandPubSubType, holdfast::telemetry::ActuatorCommand>(data, size, &gate); break;
    case 5: one<m::ControllerStatus, m::ControllerStatusPubSubType, holdfast::telemetry::ControllerStatus>(data, size, &gate); break;
    case 6: one<m::AllocatorStatus, m::AllocatorStatusPubSubType, holdfast::telemetry::AllocatorStatus>(data, size, &gate); break;
    case 7: one<m::Imu, m::ImuPubSubType, holdfast::telemetry::Imu>(data, size, &gate); break;
    case 8: one<m::Attitude, m::AttitudePubSubType, holdfast::telemetry::Attitude>(data, size, &gate); break;
    case 9: one<m::Depth, m::DepthPubSubType, holdfast::telemetry::Depth>(data, size, &gate); break;
    case 10: one<m::Dvl, m::DvlPubSubType, holdfast::telemetry::Dvl>(data, size, &gate); break;
    case 11: one<m::PositionFix, m::PositionFixPubSubType, holdfast::telemetry::PositionFix>(data, size, &gate); break;
    case 12: one<m::SensorSync, m::SensorSyncPubSubType, holdfast::telemetry::SensorSync>(data, size, &gate); break;
    case 13: one<m::NavigationState, m::NavigationStatePubSubType, holdfast::telemetry::NavigationState>(data, size, &gate); break;
    case 14: one<m::OperatorCommand, m::OperatorCommandPubSubType, holdfast::telemetry::OperatorCommand>(data, size, &gate); break;
    case 15: one<m::Event, m::EventPubSubType, holdfast::telemetry::Event>(data, size, &gate); break;
    case 16: one<m::VehicleHealth, m::VehicleHealthPubSubType, holdfast::telemetry::VehicleHealth>(data, size, &gate); break;
    case 17: one<m::LinkControllerStatus, m::LinkControllerStatusPubSubType, holdfast::telemetry::LinkControllerStatus>(data, size, &gate); break;
    default: one<m::LinkAllocatorStatus, m::LinkAllocatorStatusPubSubType, holdfast::telemetry::LinkAllocatorStatus>(data, size, &gate); break;
  }
  return 0;
}
