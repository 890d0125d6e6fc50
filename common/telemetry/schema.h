// What makes a Holdfast log self-describing: the FileDescriptorSet of every
// telemetry message (channel "holdfast.schema"), the channel -> type map, and
// decoding with the log's own schema (or, if it is missing, the one compiled
// in).
#pragma once

#include <map>
#include <memory>
#include <string>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/dynamic_message.h>
#include <google/protobuf/message.h>

namespace holdfast::telemetry {

inline constexpr const char* kSchemaChannel = "holdfast.schema";
inline constexpr const char* kRunChannel = "holdfast.run";
inline constexpr const char* kLoggerChannel = "holdfast.logger";

// Protobuf prints every failed parse to stderr; readers of damaged logs
// report damage themselves, so the tools turn those messages off.
void quietProtobufLogs();

// Serialized google.protobuf.FileDescriptorSet of the telemetry messages.
std::string schemaBytes();
// DDS topic / log channel -> Protobuf message full name.
const std::map<std::string, std::string>& channelTypes();

class Decoder {
 public:
  // No schema from a log yet: the compiled-in descriptors.
  Decoder();
  ~Decoder();
  // Adopts the schema of a log (a serialized FileDescriptorSet); false and a
  // reason when it cannot be used (the compiled-in one stays).
  bool useSchema(const std::string& bytes, std::string* why);
  void setChannelTypes(const std::map<std::string, std::string>& types) { types_ = types; }
  // The message type of a channel, or "" when unknown.
  std::string typeOf(const std::string& channel) const;
  // Parses `data` as the channel's type; nullptr when unknown or undecodable.
  std::unique_ptr<google::protobuf::Message> decode(const std::string& channel, const std::string& data) const;
  bool fromLog() const { return pool_ != nullptr; }

 private:
  std::map<std::string, std::string> types_;
  std::unique_ptr<google::protobuf::DescriptorPool> pool_;
  std::unique_ptr<google::protobuf::DynamicMessageFactory> factory_;
};

}  // namespace holdfast::telemetry
