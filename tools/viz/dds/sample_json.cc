#include "tools/viz/dds/sample_json.h"

#include <string>

#include "runtime/dds/topics.h"
#include "tools/viz/dds/topic_bridge.h"

namespace firefleet::viz {
namespace {

using nlohmann::json;

// Field `name` of `m`; fixed-size strings as std::string.
#define FIELD(name) {#name, Plain(m.name())}
template <typename T>
const T& Plain(const T& v) {
  return v;
}
template <size_t N>
std::string Plain(const eprosima::fastrtps::fixed_string<N>& s) {
  return s.to_string();
}

json ToJson(const msg::WorldTick& m) {
  return {FIELD(episode), FIELD(t), FIELD(tau), FIELD(u_limit), FIELD(agents), FIELD(healthy),
          FIELD(on_fire), FIELD(burnt)};
}
json ToJson(const msg::ForestFrame& m) {
  return {FIELD(episode), FIELD(t), FIELD(tau), FIELD(height), FIELD(width), FIELD(cells)};
}
json ToJson(const msg::EpisodeResult& m) {
  return {FIELD(episode),   FIELD(seed),      FIELD(f),         FIELD(healthy),
          FIELD(on_fire),   FIELD(burnt),     FIELD(t_final),   FIELD(tau_final),
          FIELD(drops),     FIELD(truncated), FIELD(forest_digest), FIELD(rejected),
          FIELD(missed_commands), FIELD(last)};
}
json ToJson(const msg::CameraImage& m) {
  return {FIELD(agent_id), FIELD(episode), FIELD(tau), FIELD(x), FIELD(y), FIELD(h), FIELD(w), FIELD(pixels)};
}
json ToJson(const msg::FireAlert& m) {
  return {FIELD(episode), FIELD(qx), FIELD(qy), FIELD(world)};
}
json ToJson(const msg::Beacon& m) {
  return {FIELD(agent_id), FIELD(episode), FIELD(tau), FIELD(x), FIELD(y)};
}
json ToJson(const msg::RadioFrame& m) {
  json beacons = json::array();
  for (const msg::BeaconPosition& b : m.beacons()) {
    beacons.push_back({{"agent_id", b.agent_id()}, {"x", b.x()}, {"y", b.y()}});
  }
  return {FIELD(episode), FIELD(tau), {"beacons", beacons}};
}
json ToJson(const msg::AgentCommand& m) {
  return {FIELD(agent_id), FIELD(episode), FIELD(tau), FIELD(dx), FIELD(dy), FIELD(drop), FIELD(to_station)};
}
json ToJson(const msg::AgentStatus& m) {
  return {FIELD(agent_id), FIELD(episode),    FIELD(tau),   FIELD(tank),     FIELD(memory),
          FIELD(needs_refill), FIELD(nearest_id), FIELD(ready), FIELD(rejected), FIELD(policy)};
}
json ToJson(const msg::RefillRequest& m) {
  return {FIELD(agent_id), FIELD(episode), FIELD(request_seq), FIELD(tau)};
}
json ToJson(const msg::RefillGrant& m) {
  return {FIELD(agent_id), FIELD(episode), FIELD(request_seq), FIELD(granted), FIELD(amount), FIELD(x), FIELD(y)};
}
json ToJson(const msg::StationInfo& m) { return {FIELD(x), FIELD(y), FIELD(stock), FIELD(grants)}; }
json ToJson(const msg::RobotPose& m) {
  return {FIELD(agent_id), FIELD(episode),  FIELD(tau),    FIELD(step),    FIELD(stamp_s),
          FIELD(x),        FIELD(y),        FIELD(theta),  FIELD(v),       FIELD(omega),
          FIELD(odometry_m), FIELD(goal_x), FIELD(goal_y), FIELD(has_goal), FIELD(arrived),
          FIELD(from_x),   FIELD(from_y),   FIELD(has_from)};
}
#undef FIELD

template <typename T>
std::optional<json> Convert(const std::vector<std::uint8_t>& cdr) {
  T sample;
  if (!DecodeSample(cdr, &sample)) return std::nullopt;
  return ToJson(sample);
}

}  // namespace

std::optional<json> SampleToJson(int topic, const std::vector<std::uint8_t>& cdr) {
  if (topic < 0 || topic >= static_cast<int>(AllTopics().size())) return std::nullopt;
  const std::string& name = AllTopics()[topic].name;
  if (name == dds::kTickTopic) return Convert<msg::WorldTick>(cdr);
  if (name == dds::kForestTopic) return Convert<msg::ForestFrame>(cdr);
  if (name == dds::kResultTopic) return Convert<msg::EpisodeResult>(cdr);
  if (name == dds::kCameraTopic) return Convert<msg::CameraImage>(cdr);
  if (name == dds::kFireAlertTopic) return Convert<msg::FireAlert>(cdr);
  if (name == dds::kBeaconTopic) return Convert<msg::Beacon>(cdr);
  if (name == dds::kRadioFrameTopic) return Convert<msg::RadioFrame>(cdr);
  if (name == dds::kCommandTopic) return Convert<msg::AgentCommand>(cdr);
  if (name == dds::kStatusTopic) return Convert<msg::AgentStatus>(cdr);
  if (name == dds::kRefillRequestTopic) return Convert<msg::RefillRequest>(cdr);
  if (name == dds::kRefillGrantTopic) return Convert<msg::RefillGrant>(cdr);
  if (name == dds::kStationInfoTopic) return Convert<msg::StationInfo>(cdr);
  if (name == dds::kPoseTopic) return Convert<msg::RobotPose>(cdr);
  return std::nullopt;
}

}  // namespace firefleet::viz
