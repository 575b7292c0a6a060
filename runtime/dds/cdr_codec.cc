#include "runtime/dds/cdr_codec.h"

#include <cstring>

#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/rtps/common/SerializedPayload.h>

#include "runtime/core/check.h"

namespace firefleet::dds {

using eprosima::fastrtps::rtps::SerializedPayload_t;

CdrCodec::CdrCodec(eprosima::fastdds::dds::TopicDataType* type) : type_(type) {}
CdrCodec::CdrCodec(CdrCodec&&) noexcept = default;
CdrCodec& CdrCodec::operator=(CdrCodec&&) noexcept = default;
CdrCodec::~CdrCodec() = default;

std::vector<std::uint8_t> CdrCodec::Encode(const void* sample) const {
  SerializedPayload_t payload(type_->m_typeSize);
  FIREFLEET_THROW_UNLESS(type_->serialize(const_cast<void*>(sample), &payload),
                         "cannot serialize a ", type_->getName(), " sample");
  return {payload.data, payload.data + payload.length};
}

bool CdrCodec::Decode(const std::vector<std::uint8_t>& cdr, void* sample) const {
  if (cdr.size() < 4 || cdr.size() > type_->m_typeSize) return false;
  SerializedPayload_t payload(static_cast<std::uint32_t>(cdr.size()));
  std::memcpy(payload.data, cdr.data(), cdr.size());
  payload.length = static_cast<std::uint32_t>(cdr.size());
  try {
    return type_->deserialize(&payload, sample);
  } catch (...) {
    // Fast-CDR throws on truncated or inconsistent data: a corrupt sample, not a crash.
    return false;
  }
}

std::string CdrCodec::type_name() const { return type_->getName(); }

}  // namespace firefleet::dds
