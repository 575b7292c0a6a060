// A recording in MCAP (runtime/mcap): one channel per firefleet topic, its schema the topic's
// OMG IDL text (schema encoding "omgidl", named like firefleet::msg::WorldTick) and its messages
// the CDR bytes with their encapsulation header as they travel on the wire (message encoding
// "cdr"), which is how Foxglove and rosbag2 read DDS data; plus derived channels for Foxglove's
// panels (tools/viz/foxglove.h). The recorder's key/values go into a Metadata record named
// "firefleet". RecordingReader (recording.h) reads these files as it reads SQLite ones.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "runtime/mcap/mcap_writer.h"

namespace firefleet::viz {

// Name of the Metadata record with the recorder's key/values, and the channel metadata key that
// marks a channel as a firefleet DDS topic (its value: the IDL type name).
inline constexpr const char* kMcapMetadataName = "firefleet";
inline constexpr const char* kMcapDdsTypeKey = "dds_type";
// Metadata key: the recording's start, ns since the Unix epoch (log times are start + t_ns).
inline constexpr const char* kMcapStartKey = "start_time_ns";

class McapRecordingWriter {
 public:
  // Creates `path` (an existing file is an error unless `overwrite`) with `meta` stored in the
  // "firefleet" Metadata record. The recording starts now (system clock).
  McapRecordingWriter(const std::string& path,
                      const std::vector<std::pair<std::string, std::string>>& meta, bool overwrite,
                      const mcap::WriterOptions& options);

  // A firefleet DDS topic: `type` is its IDL type name (the schema name), `idl` the OMG IDL text
  // that defines it. Returns the channel index (0, 1, ... in call order, shared with AddChannel).
  int AddTopic(const std::string& name, const std::string& type, const std::string& idl);
  // The same with another schema: `schema_name` of encoding `schema_encoding` (e.g.
  // "firefleet_msgs/msg/WorldTick", "ros2msg") with text `schema`; messages are still CDR.
  int AddTopic(const std::string& name, const std::string& type, const std::string& schema_name,
               const std::string& schema_encoding, const std::string& schema);
  // A derived channel (no DDS topic): CDR messages of schema `schema_name` defined by `idl`.
  int AddChannel(const std::string& topic, const std::string& schema_name, const std::string& idl);
  // A derived channel with messages of `message_encoding` (e.g. "json") and a schema of
  // `schema_encoding` (e.g. "jsonschema").
  int AddChannel(const std::string& topic, const std::string& message_encoding,
                 const std::string& schema_name, const std::string& schema_encoding,
                 const std::string& schema);
  // Appends one message received `t_ns` after the start.
  void Append(int channel, std::int64_t t_ns, const std::uint8_t* data, size_t size);
  // Writes the open chunk and flushes it: everything appended survives a kill of this process.
  void Flush() { writer_.Flush(); }
  // Writes the summary and closes the file (also done by the destructor).
  void Close() { writer_.Close(); }

  // The recording's start, ns since the Unix epoch.
  std::uint64_t start_ns() const { return start_ns_; }
  std::int64_t samples() const { return static_cast<std::int64_t>(writer_.messages()); }
  std::uint32_t chunks() const { return writer_.chunks(); }
  size_t open_chunk_bytes() const { return writer_.open_chunk_bytes(); }

 private:
  std::uint16_t SchemaFor(const std::string& name, const std::string& encoding,
                          const std::string& text);

  std::uint64_t start_ns_;
  mcap::Writer writer_;
  std::map<std::pair<std::string, std::string>, std::uint16_t> schema_ids_;  // (encoding, name)
  std::vector<std::uint16_t> channel_ids_;
  std::vector<std::uint32_t> sequence_;
};

}  // namespace firefleet::viz
