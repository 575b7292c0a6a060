// What Foxglove draws of firefleet's samples: every forest frame becomes a foxglove.Grid (JSON),
// every camera image (the true pose the server gives an agent at each step) and the station's info
// a foxglove.SceneUpdate (tools/viz/foxglove.h). Used by the recorder's MCAP channels; samples are
// decoded and checked first, and a sample that fails is counted, never drawn.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "tools/viz/foxglove.h"

namespace firefleet::viz {

// The derived channels' topics.
inline constexpr const char* kFoxgloveGridTopic = "firefleet/foxglove/forest";
inline constexpr const char* kFoxgloveSceneTopic = "firefleet/foxglove/scene";

// The schema given to the DDS topics' channels; their messages are the CDR bytes of the wire
// either way. kRos2Msg: the type as ROS 2 .msg text (firefleet_msgs/msg/WorldTick), which every
// Foxglove-compatible viewer decodes; kOmgIdl: the IDL file that defines it
// (firefleet::msg::WorldTick), which only newer Foxglove releases read.
enum class RawSchema { kRos2Msg, kOmgIdl };
// "ros2msg" or "omgidl" (the --schema-encoding values). Throws firefleet::Error otherwise.
RawSchema ParseRawSchema(const std::string& text);

// A channel as Foxglove sees it (MCAP channel or WebSocket advertisement).
struct FoxgloveChannel {
  std::string topic, schema_name, schema;
  std::string schema_encoding;  // "ros2msg" / "omgidl" (DDS topics) or "jsonschema" (derived)
  std::string encoding;         // message encoding: "cdr" (DDS topics) or "json" (derived)
  int dds_topic = -1;           // its index in AllTopics(), or -1 for a derived channel
  std::string dds_type;         // the IDL type name of a DDS topic ("" for a derived channel)
};

// Every channel, in a fixed order: channel i < AllTopics().size() is DDS topic i (its schema as
// `raw` says), then the grid (GridChannel()) and the scene (SceneChannel()) that FoxgloveView
// derives, as JSON with Foxglove's JSON Schemas.
const std::vector<FoxgloveChannel>& FoxgloveChannels(RawSchema raw = RawSchema::kRos2Msg);
int GridChannel();
int SceneChannel();

class FoxgloveView {
 public:
  struct Message {
    int channel;  // an index into FoxgloveChannels()
    std::vector<std::uint8_t> data;  // the channel's encoding (JSON text)
  };

  // The derived messages of one sample of AllTopics()[topic] (CDR with encapsulation), stamped
  // `stamp_ns` (ns since the Unix epoch): a forest frame gives its Grid; a camera image moves its
  // agent and gives nothing; a tick, and the station's info, give one SceneUpdate with the whole
  // scene (every agent seen in the tick's episode, at its latest pose, and the station). Each
  // scene message is complete, so a viewer that seeks (and shows the last message of a topic)
  // draws every UAV. Samples of other topics give nothing.
  std::vector<Message> OnSample(int topic, const std::vector<std::uint8_t>& cdr, std::uint64_t stamp_ns);

  // Samples that did not decode or failed a check (sizes, ids, positions, too many agents).
  std::int64_t rejected() const { return rejected_; }

  // Agents kept for the scene at most (the IDL's radio frame bound); more ids are rejected.
  static constexpr size_t kMaxAgents = 1024;

 private:
  struct Pose {
    std::uint32_t episode;
    double x, y;
  };
  std::vector<Message> Scene(std::uint64_t stamp_ns) const;

  std::int64_t rejected_ = 0;
  std::uint32_t episode_ = 0;           // of the latest tick
  std::map<std::uint32_t, Pose> agents_;  // by agent id
  std::optional<foxglove::SceneThing> station_;
  std::optional<foxglove::SceneThing> wind_;  // from the fire alert's world, when it blows
};

}  // namespace firefleet::viz
