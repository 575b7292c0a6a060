#include "tools/viz/mcap_recording.h"

#include <chrono>

#include "runtime/core/check.h"

namespace firefleet::viz {

namespace {
std::uint64_t NowNs() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}
}  // namespace

McapRecordingWriter::McapRecordingWriter(
    const std::string& path, const std::vector<std::pair<std::string, std::string>>& meta,
    bool overwrite, const mcap::WriterOptions& options)
    : start_ns_(NowNs()), writer_(path, options, overwrite) {
  std::map<std::string, std::string> m(meta.begin(), meta.end());
  m[kMcapStartKey] = std::to_string(start_ns_);
  writer_.AddMetadata(kMcapMetadataName, m);
}

std::uint16_t McapRecordingWriter::SchemaFor(const std::string& name, const std::string& encoding,
                                             const std::string& text) {
  auto it = schema_ids_.find({encoding, name});
  if (it == schema_ids_.end()) {
    it = schema_ids_.emplace(std::pair{encoding, name}, writer_.AddSchema(name, encoding, text))
             .first;
  }
  return it->second;
}

int McapRecordingWriter::AddTopic(const std::string& name, const std::string& type,
                                  const std::string& idl) {
  return AddTopic(name, type, type, "omgidl", idl);
}

int McapRecordingWriter::AddTopic(const std::string& name, const std::string& type,
                                  const std::string& schema_name,
                                  const std::string& schema_encoding, const std::string& schema) {
  channel_ids_.push_back(writer_.AddChannel(SchemaFor(schema_name, schema_encoding, schema), name,
                                            "cdr", {{kMcapDdsTypeKey, type}}));
  sequence_.push_back(0);
  return static_cast<int>(channel_ids_.size() - 1);
}

int McapRecordingWriter::AddChannel(const std::string& topic, const std::string& schema_name,
                                    const std::string& idl) {
  return AddChannel(topic, "cdr", schema_name, "omgidl", idl);
}

int McapRecordingWriter::AddChannel(const std::string& topic, const std::string& message_encoding,
                                    const std::string& schema_name,
                                    const std::string& schema_encoding, const std::string& schema) {
  channel_ids_.push_back(
      writer_.AddChannel(SchemaFor(schema_name, schema_encoding, schema), topic, message_encoding));
  sequence_.push_back(0);
  return static_cast<int>(channel_ids_.size() - 1);
}

void McapRecordingWriter::Append(int channel, std::int64_t t_ns, const std::uint8_t* data,
                                 size_t size) {
  FIREFLEET_THROW_UNLESS(channel >= 0 && channel < static_cast<int>(channel_ids_.size()),
                         "recording: unknown channel index ", channel);
  const std::uint64_t at = start_ns_ + static_cast<std::uint64_t>(std::max<std::int64_t>(t_ns, 0));
  writer_.Write(channel_ids_[channel], ++sequence_[channel], at, at, data, size);
}

}  // namespace firefleet::viz
