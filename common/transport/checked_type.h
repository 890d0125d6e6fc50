// The type support every topic type is registered with. fastddsgen 2.x's
// generated deserialize() catches only NotEnoughMemoryException: a sample
// whose encapsulation is not CDR makes Fast CDR throw BadParamException out
// of DataReader::take_next_sample, and the process ends in std::terminate.
// One malformed packet from anything that reaches the vehicle's UDP would end
// the controller (issue #16, found by tests/fuzz/sample_fuzz.cpp; the input
// is in tests/fuzz/corpus/sample/). This refuses such a sample instead, as
// the generated code does for a short one; the reader never sees it.
#pragma once

#include <fastcdr/exceptions/Exception.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <exception>

namespace holdfast::transport {

template <typename PubSub>
class CheckedType : public PubSub {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return PubSub::deserialize(payload, data);
    } catch (const eprosima::fastcdr::exception::Exception&) {
      return false;
    } catch (const std::exception&) {
      return false;
    }
  }
};

}  // namespace holdfast::transport
