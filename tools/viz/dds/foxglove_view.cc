#include "tools/viz/dds/foxglove_view.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "runtime/core/check.h"
#include "runtime/dds/topics.h"
#include "tools/viz/dds/idl_texts.h"
#include "tools/viz/dds/ros2msg_texts.h"
#include "tools/viz/dds/topic_bridge.h"
#include "tools/viz/foxglove.h"

namespace firefleet::viz {
namespace {

// Bounds of what is drawn: the IDL's largest lattice, and positions within a few cells of it.
constexpr int kMaxSide = 256;
constexpr double kMaxCoordinate = kMaxSide + 16;
constexpr std::uint32_t kMaxAgentId = 1 << 20;

bool Plausible(double x, double y) {
  return x >= -16 && x <= kMaxCoordinate && y >= -16 && y <= kMaxCoordinate;
}

// The value of `name=` in a fire alert's world text ("... wind-speed=8 ..."), or NaN.
double WorldValue(const std::string& world, const std::string& name) {
  const std::string key = name + "=";
  for (std::size_t at = world.find(key); at != std::string::npos; at = world.find(key, at + 1)) {
    if (at > 0 && world[at - 1] != ' ') continue;
    try {
      return std::stod(world.substr(at + key.size()));
    } catch (const std::exception&) {
      return std::nan("");
    }
  }
  return std::nan("");
}

}  // namespace

RawSchema ParseRawSchema(const std::string& text) {
  if (text == "ros2msg") return RawSchema::kRos2Msg;
  if (text == "omgidl") return RawSchema::kOmgIdl;
  FIREFLEET_THROW("--schema-encoding must be ros2msg or omgidl, got '", text, "'");
}

const std::vector<FoxgloveChannel>& FoxgloveChannels(RawSchema raw) {
  auto make = [](RawSchema r) {
    std::vector<FoxgloveChannel> v;
    for (const TopicSpec& t : AllTopics()) {
      const int index = static_cast<int>(v.size());
      if (r == RawSchema::kRos2Msg) {
        const Ros2Msg& m = Ros2MsgOf(t.type);
        v.push_back({t.name, m.name, m.schema, "ros2msg", "cdr", index, t.type});
      } else {
        v.push_back({t.name, t.type, IdlTextOf(t.type), "omgidl", "cdr", index, t.type});
      }
    }
    for (const auto& [topic, schema] :
         {std::pair{kFoxgloveGridTopic, "Grid"}, std::pair{kFoxgloveSceneTopic, "SceneUpdate"}}) {
      v.push_back({topic, std::string("foxglove.") + schema, foxglove::JsonSchemaOf(schema),
                   foxglove::kSchemaEncoding, foxglove::kMessageEncoding, -1, ""});
    }
    return v;
  };
  static const std::vector<FoxgloveChannel> kRos2 = make(RawSchema::kRos2Msg);
  static const std::vector<FoxgloveChannel> kIdl = make(RawSchema::kOmgIdl);
  return raw == RawSchema::kRos2Msg ? kRos2 : kIdl;
}

int GridChannel() { return static_cast<int>(AllTopics().size()); }
int SceneChannel() { return static_cast<int>(AllTopics().size()) + 1; }

std::vector<FoxgloveView::Message> FoxgloveView::Scene(std::uint64_t stamp_ns) const {
  std::vector<foxglove::SceneThing> things;
  for (const auto& [id, pose] : agents_) {
    if (pose.episode != episode_) continue;  // not seen in this episode
    const std::string name = std::to_string(id);
    things.push_back({"agent_" + name, pose.x, pose.y, false, name});
  }
  if (station_) things.push_back(*station_);
  if (wind_) things.push_back(*wind_);
  if (things.empty()) return {};
  return {{SceneChannel(), foxglove::EncodeSceneUpdate(stamp_ns, things)}};
}

std::vector<FoxgloveView::Message> FoxgloveView::OnSample(int topic, const std::vector<std::uint8_t>& cdr,
                                                          std::uint64_t stamp_ns) {
  static const int kForest = TopicIndex(dds::kForestTopic);
  static const int kCamera = TopicIndex(dds::kCameraTopic);
  static const int kStation = TopicIndex(dds::kStationInfoTopic);
  static const int kTick = TopicIndex(dds::kTickTopic);
  static const int kAlert = TopicIndex(dds::kFireAlertTopic);
  if (topic == kAlert) {
    msg::FireAlert a;
    if (!DecodeSample(cdr, &a)) {
      ++rejected_;
      return {};
    }
    const std::string world = a.world().to_string();
    const double speed = WorldValue(world, "wind-speed");
    const double direction = WorldValue(world, "wind-direction");
    wind_.reset();
    if (std::isfinite(speed) && speed > 0 && speed <= 60 && std::isfinite(direction)) {
      foxglove::SceneThing w{"wind", 0.0, 0.0, false, "wind"};
      w.wind = true;
      w.wind_speed = speed;
      w.wind_direction_deg = direction;
      char label[64];
      std::snprintf(label, sizeof label, "wind %.3g m/s", speed);
      w.label = label;
      wind_ = w;
    }
    return Scene(stamp_ns);
  }
  if (topic == kForest) {
    msg::ForestFrame f;
    if (!DecodeSample(cdr, &f) || f.height() == 0 || f.width() == 0 || f.height() > kMaxSide ||
        f.width() > kMaxSide || f.cells().size() != static_cast<size_t>(f.height()) * f.width()) {
      ++rejected_;
      return {};
    }
    return {{GridChannel(), foxglove::EncodeForestGrid(stamp_ns, f.height(), f.width(), f.cells())}};
  }
  if (topic == kCamera) {
    msg::CameraImage c;
    if (!DecodeSample(cdr, &c) || c.agent_id() > kMaxAgentId || !Plausible(c.x(), c.y()) ||
        (agents_.size() >= kMaxAgents && !agents_.contains(c.agent_id()))) {
      ++rejected_;
      return {};
    }
    agents_[c.agent_id()] = {c.episode(), static_cast<double>(c.x()), static_cast<double>(c.y())};
    return {};
  }
  if (topic == kTick) {
    msg::WorldTick t;
    if (!DecodeSample(cdr, &t)) {
      ++rejected_;
      return {};
    }
    episode_ = t.episode();
    return Scene(stamp_ns);
  }
  if (topic == kStation) {
    msg::StationInfo s;
    if (!DecodeSample(cdr, &s) || !Plausible(s.x(), s.y())) {
      ++rejected_;
      return {};
    }
    station_ = foxglove::SceneThing{"station", static_cast<double>(s.x()), static_cast<double>(s.y()), true,
                                    "station"};
    return Scene(stamp_ns);
  }
  return {};
}

}  // namespace firefleet::viz
