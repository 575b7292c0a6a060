// The CDR bytes of a firefleet message, exactly as the wire carries them (encapsulation header
// included), for the tools that record, replay and bridge samples (tools/viz/dds) without
// touching Fast DDS's type support themselves.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "runtime/dds/participant.h"

namespace firefleet::dds {

class CdrCodec {
 public:
  // The codec of message type T (one of the IDL structs, as NewTopicType).
  template <typename T>
  static CdrCodec For() {
    return CdrCodec(NewTopicType<T>());
  }
  CdrCodec(CdrCodec&&) noexcept;
  CdrCodec& operator=(CdrCodec&&) noexcept;
  ~CdrCodec();

  // The CDR of `sample` (a T of For<T>). Throws firefleet::Error when it cannot be serialised.
  std::vector<std::uint8_t> Encode(const void* sample) const;
  // Fills `sample` (a T) from `cdr`; false for bytes that do not decode (shorter than the
  // encapsulation header, longer than the type's largest sample, or inconsistent: Fast-CDR's
  // exceptions are caught).
  bool Decode(const std::vector<std::uint8_t>& cdr, void* sample) const;
  // The IDL type name (firefleet::msg::WorldTick).
  std::string type_name() const;

 private:
  explicit CdrCodec(eprosima::fastdds::dds::TopicDataType* type);
  std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type_;
};

}  // namespace firefleet::dds
