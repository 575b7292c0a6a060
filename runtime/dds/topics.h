// Every firefleet topic: its name, IDL type and QoS, in one place (docs/topics.md mirrors this).
#pragma once

#include <chrono>
#include <string>

#include "firefleet/msg/agent.h"
#include "firefleet/msg/robot.h"
#include "firefleet/msg/sensor.h"
#include "firefleet/msg/station.h"
#include "firefleet/msg/world.h"
#include "runtime/dds/participant.h"

namespace firefleet::dds {

// Topic names.
inline constexpr const char* kTickTopic = "firefleet/world/tick";
inline constexpr const char* kForestTopic = "firefleet/world/forest";
inline constexpr const char* kResultTopic = "firefleet/world/result";
inline constexpr const char* kCameraTopic = "firefleet/sensor/camera";
inline constexpr const char* kFireAlertTopic = "firefleet/radio/fire_alert";
inline constexpr const char* kBeaconTopic = "firefleet/radio/beacon";
inline constexpr const char* kRadioFrameTopic = "firefleet/radio/frame";
inline constexpr const char* kCommandTopic = "firefleet/agent/command";
inline constexpr const char* kStatusTopic = "firefleet/agent/status";
inline constexpr const char* kRefillRequestTopic = "firefleet/station/refill_request";
inline constexpr const char* kRefillGrantTopic = "firefleet/station/refill_grant";
inline constexpr const char* kStationInfoTopic = "firefleet/station/info";
inline constexpr const char* kPoseTopic = "firefleet/robot/pose";
// --radio fused: an agent's camera image and radio frame of one step in one sample.
inline constexpr const char* kStepInputTopic = "firefleet/sensor/step_input";

// Camera images travel in one DDS partition per agent ("camera_K"; the server has one writer per
// agent), so each agent's reader matches only its own image writer: no other agent's image, and
// no reliable-protocol GAP for it, ever reaches the agent (a content filter on one shared writer
// sends each reader a GAP for every image filtered out, and filters on the reader side beyond
// 32 readers). Monitors and the recorder read all of them with kAllCamerasPartition.
inline std::string CameraPartition(int agent_id) { return "camera_" + std::to_string(agent_id); }
inline constexpr const char* kAllCamerasPartition = "camera_*";

// QoS per topic: {reliable, transient_local, depth per instance}.
// The clock: late joiners see the current tick.
inline constexpr TopicQos kTickQos{true, true, 1};
// Forest frames: viewers joining late get the last lattice.
inline constexpr TopicQos kForestQos{true, true, 1};
// Results of every episode stay available to late monitors.
inline constexpr TopicQos kResultQos{true, true, 64};
// One image per agent (keyed by agent_id); an agent (re)joining gets its current image.
inline constexpr TopicQos kCameraQos{true, true, 1};
inline constexpr TopicQos kFireAlertQos{true, true, 1};
// A radio: best effort, only the latest beacon per agent matters; agents re-send while waiting.
inline constexpr TopicQos kBeaconQos{false, false, 1};
// The relayed radio (fire_server --radio relay): best effort like the beacons it carries; the
// server re-broadcasts a frame when an agent re-sends a beacon it already relayed. Depth 4 so
// that a re-broadcast does not evict the previous step's frame before a slow agent takes it.
inline constexpr TopicQos kRadioFrameQos{false, false, 4};
// The fused step input (--radio fused): it is the agent's camera image, so its QoS is the
// camera's (reliable, transient-local, one per agent, in the agent's camera_K partition). The
// radio frame inside it becomes reliable too; a lost step input is repaired like an image.
inline constexpr TopicQos kStepInputQos = kCameraQos;
// Commands: reliable; transient-local so a command written just before the server's reader
// matched still arrives. Readers keep a deeper history so a flood on one key cannot evict the
// real agent's command before the server takes it.
inline constexpr TopicQos kCommandWriterQos{true, true, 1};
inline constexpr TopicQos kCommandReaderQos{true, true, 64};
// Status: reliable + transient-local so that the server sees every agent's "ready" announcement.
inline constexpr TopicQos kStatusQos{true, true, 1};
inline constexpr TopicQos kRefillQos{true, false, 8};
inline constexpr TopicQos kStationInfoQos{true, true, 1};
// Robot poses (uav_agent --vehicle unicycle): one per control step and robot, best effort like a
// tracker's stream; only the newest pose matters. Depth 8 so a reader that is a few control steps
// behind still sees each robot's recent steps (the tracker checks collisions step by step).
inline constexpr TopicQos kPoseQos{false, false, 8};

// Readers of the topics they check for their owner (dds::SourceBinding, fire_server's roster)
// keep a deep history per key, so that a flood of forged samples on the same key cannot evict
// the owner's sample before the node takes it and checks who sent it. (A flood faster than a
// node drains still can: that is load, docs/security.md.)
inline constexpr int kGuardedReaderDepth = 64;
constexpr TopicQos Guarded(TopicQos q) {
  if (q.depth < kGuardedReaderDepth) q.depth = kGuardedReaderDepth;
  return q;
}

// Topics one node writes are bound to that node's participant (dds::SourceBinding). A live node
// is heard at least every keep-alive period (fire_server re-sends its tick while it waits,
// base_station its info); a reader re-binds to a new participant after the silence period (a
// restarted node).
inline constexpr std::chrono::milliseconds kServerKeepAlive{250};
inline constexpr std::chrono::milliseconds kServerSilence{1000};
inline constexpr std::chrono::milliseconds kStationKeepAlive{1000};
inline constexpr std::chrono::milliseconds kStationSilence{10000};

template <>
eprosima::fastdds::dds::TopicDataType* NewTopicType<msg::WorldTick>();
template <>
eprosima::fastdds::dds::TopicDataType* NewTopicType<msg::ForestFrame>();
template <>
eprosima::fastdds::dds::TopicDataType* NewTopicType<msg::FireAlert>();
template <>
eprosima::fastdds::dds::TopicDataType* NewTopicType<msg::EpisodeResult>();
template <>
eprosima::fastdds::dds::TopicDataType* NewTopicType<msg::CameraImage>();
template <>
eprosima::fastdds::dds::TopicDataType* NewTopicType<msg::Beacon>();
template <>
eprosima::fastdds::dds::TopicDataType* NewTopicType<msg::RadioFrame>();
template <>
eprosima::fastdds::dds::TopicDataType* NewTopicType<msg::AgentCommand>();
template <>
eprosima::fastdds::dds::TopicDataType* NewTopicType<msg::AgentStatus>();
template <>
eprosima::fastdds::dds::TopicDataType* NewTopicType<msg::RefillRequest>();
template <>
eprosima::fastdds::dds::TopicDataType* NewTopicType<msg::RefillGrant>();
template <>
eprosima::fastdds::dds::TopicDataType* NewTopicType<msg::StationInfo>();
template <>
eprosima::fastdds::dds::TopicDataType* NewTopicType<msg::RobotPose>();
template <>
eprosima::fastdds::dds::TopicDataType* NewTopicType<msg::StepInput>();

}  // namespace firefleet::dds
