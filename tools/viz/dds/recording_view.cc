#include "tools/viz/dds/recording_view.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <optional>
#include <set>

#include "runtime/core/check.h"
#include "runtime/dds/convert.h"
#include "tools/viz/dds/topic_bridge.h"

namespace firefleet::viz {
namespace {

// Largest step number accepted from a recording (a bound on memory for poses).
constexpr std::int64_t kMaxTau = 10'000'000;

template <typename T>
T DecodeOrThrow(const RecordedSample& s, const RecordingReader& r) {
  T m;
  FIREFLEET_THROW_UNLESS(DecodeSample(s.data, &m), "recording sample ", s.seq, " on ",
                         r.topics()[s.topic].name, " does not decode as ",
                         r.topics()[s.topic].type);
  return m;
}

}  // namespace

std::vector<std::uint32_t> RecordedEpisodes(const RecordingReader& recording) {
  const int forest = recording.FindTopic(dds::kForestTopic);
  std::set<std::uint32_t> episodes;
  if (forest < 0) return {};
  recording.ForEach([&](const RecordedSample& s) {
    if (s.topic == forest) episodes.insert(DecodeOrThrow<msg::ForestFrame>(s, recording).episode());
    return true;
  });
  return {episodes.begin(), episodes.end()};
}

EpisodeView ViewOfRecording(const RecordingReader& recording, std::int64_t episode) {
  if (episode < 0) {
    const std::vector<std::uint32_t> all = RecordedEpisodes(recording);
    FIREFLEET_THROW_UNLESS(!all.empty(), "the recording has no forest frame (was fire_server running?)");
    episode = all.front();
  }
  const int forest_topic = recording.FindTopic(dds::kForestTopic);
  const int camera_topic = recording.FindTopic(dds::kCameraTopic);
  const int tick_topic = recording.FindTopic(dds::kTickTopic);
  const int result_topic = recording.FindTopic(dds::kResultTopic);
  const int status_topic = recording.FindTopic(dds::kStatusTopic);
  const int station_topic = recording.FindTopic(dds::kStationInfoTopic);

  EpisodeView v;
  v.has_station = false;
  std::map<int, ForestSnapshot> frames;  // by t; the first copy of each wins
  std::map<std::int64_t, std::map<int, core::Vec2i>> camera;  // tau -> agent -> pose
  int agents = 0;
  std::string policy;
  std::optional<unsigned long long> seed;
  recording.ForEach([&](const RecordedSample& s) {
    if (s.topic == forest_topic) {
      const auto m = DecodeOrThrow<msg::ForestFrame>(s, recording);
      if (m.episode() != episode) return true;
      FIREFLEET_THROW_UNLESS(m.height() >= 1 && m.width() >= 1 &&
                                 m.cells().size() == static_cast<size_t>(m.height()) * m.width(),
                             "recording sample ", s.seq, ": forest frame of ", m.height(), " x ",
                             m.width(), " with ", m.cells().size(), " cells");
      FIREFLEET_THROW_UNLESS(v.height == 0 || (v.height == m.height() && v.width == m.width()),
                             "recording sample ", s.seq, ": lattice size changed within episode ",
                             episode);
      FIREFLEET_THROW_UNLESS(m.t() >= 0 && m.tau() >= 0 && m.tau() <= kMaxTau,
                             "recording sample ", s.seq, ": forest frame at t ", m.t(), " tau ",
                             m.tau());
      v.height = m.height();
      v.width = m.width();
      if (frames.count(m.t())) return true;
      ForestSnapshot snap;
      snap.tau = m.tau();
      snap.t = m.t();
      snap.cells.reserve(m.cells().size());
      for (std::uint8_t c : m.cells()) {
        FIREFLEET_THROW_UNLESS(c <= 2, "recording sample ", s.seq, ": cell code ", int{c});
        snap.cells.push_back(static_cast<core::Tree>(c));
      }
      frames.emplace(m.t(), std::move(snap));
    } else if (s.topic == camera_topic) {
      const auto m = DecodeOrThrow<msg::CameraImage>(s, recording);
      if (m.episode() != episode) return true;
      FIREFLEET_THROW_UNLESS(m.agent_id() < static_cast<std::uint32_t>(dds::kMaxAgents) &&
                                 m.tau() >= 0 && m.tau() <= kMaxTau,
                             "recording sample ", s.seq, ": camera image of agent ",
                             m.agent_id(), " at tau ", m.tau());
      camera[m.tau()][static_cast<int>(m.agent_id())] = {m.x(), m.y()};
      agents = std::max(agents, static_cast<int>(m.agent_id()) + 1);
    } else if (s.topic == tick_topic) {
      const auto m = DecodeOrThrow<msg::WorldTick>(s, recording);
      if (m.episode() == episode && m.agents() >= 0 && m.agents() <= dds::kMaxAgents) {
        agents = std::max(agents, static_cast<int>(m.agents()));
      }
    } else if (s.topic == result_topic) {
      const auto m = DecodeOrThrow<msg::EpisodeResult>(s, recording);
      if (m.episode() == episode) seed = m.seed();
    } else if (s.topic == status_topic) {
      const auto m = DecodeOrThrow<msg::AgentStatus>(s, recording);
      if (m.episode() == episode && policy.empty()) policy = m.policy();
    } else if (s.topic == station_topic) {
      const auto m = DecodeOrThrow<msg::StationInfo>(s, recording);
      v.station = {m.x(), m.y()};
      v.has_station = true;
    }
    return true;
  });
  FIREFLEET_THROW_UNLESS(!frames.empty(), "episode ", episode, " has no forest frame in the recording");
  for (auto& [t, snap] : frames) v.forests.push_back(std::move(snap));
  std::stable_sort(v.forests.begin(), v.forests.end(),
                   [](const ForestSnapshot& a, const ForestSnapshot& b) { return a.tau < b.tau; });

  // Poses at every step 0 .. last image; gaps keep the previous pose (or the first known one).
  if (!camera.empty() && agents > 0) {
    const std::int64_t last = camera.rbegin()->first;
    std::vector<std::optional<core::Vec2i>> current(agents);
    for (const auto& [tau, poses] : camera) {
      for (const auto& [k, p] : poses) {
        if (!current[k]) current[k] = p;
      }
    }
    for (int k = 0; k < agents; ++k) {
      if (!current[k]) current[k] = v.station;  // never seen: parked at the station
    }
    v.poses.resize(static_cast<size_t>(last) + 1);
    for (std::int64_t tau = 0; tau <= last; ++tau) {
      auto it = camera.find(tau);
      if (it != camera.end()) {
        for (const auto& [k, p] : it->second) current[k] = p;
      }
      auto& step = v.poses[static_cast<size_t>(tau)];
      step.resize(agents);
      for (int k = 0; k < agents; ++k) step[k] = *current[k];
    }
  }
  if (agents == 0) policy = "none";
  const std::string run = seed ? "seed " + std::to_string(*seed)
                              : "episode " + std::to_string(static_cast<long long>(episode));
  v.title = SettingsTitle(policy.empty() ? "?" : policy, agents, run, v.height, v.width,
                          InitialFireSide(v.forests.front()));  // frames: checked above
  v.Validate();
  return v;
}

ProjectorView ProjectorOfRecording(const RecordingReader& recording,
                                   const core::robots::Arena& arena, std::int64_t episode,
                                   std::int64_t* rejected) {
  const int pose_topic = recording.FindTopic(dds::kPoseTopic);
  std::int64_t poses = 0;
  if (pose_topic >= 0) {
    recording.ForEach([&](const RecordedSample& s) {
      poses += s.topic == pose_topic;
      return poses == 0;
    });
  }
  FIREFLEET_THROW_UNLESS(poses > 0, "the recording has no robot pose (", dds::kPoseTopic,
                         "): record a run of uav_agent --vehicle unicycle, or drop --arena for the "
                         "lattice picture");
  if (episode < 0) {
    const std::vector<std::uint32_t> all = RecordedEpisodes(recording);
    FIREFLEET_THROW_UNLESS(!all.empty(), "the recording has no forest frame (was fire_server running?)");
    episode = all.front();
  }
  EpisodeView lattice = ViewOfRecording(recording, episode);
  FIREFLEET_THROW_UNLESS(lattice.height == lattice.width, "the projector view needs a square forest, "
                         "episode ", episode, " is ", lattice.height, " x ", lattice.width);
  ProjectorView v;
  v.arena = arena;
  v.side = lattice.height;
  v.forests = std::move(lattice.forests);
  v.title = lattice.title;
  std::int64_t bad = 0, kept = 0;
  recording.ForEach([&](const RecordedSample& s) {
    if (s.topic != pose_topic) return true;
    const auto m = DecodeOrThrow<msg::RobotPose>(s, recording);
    if (m.episode() != episode) return true;
    if (dds::CheckPose(m, dds::kMaxAgents, arena) != dds::Reject::kNone) {
      ++bad;
      return true;
    }
    const size_t id = m.agent_id();
    if (v.robots.size() <= id) v.robots.resize(id + 1);
    v.robots[id].push_back({.stamp_s = m.stamp_s(),
                            .tau = m.tau(),
                            .step = m.step(),
                            .x = m.x(),
                            .y = m.y(),
                            .theta = m.theta(),
                            .odometry_m = m.odometry_m(),
                            .has_goal = m.has_goal(),
                            .goal = {m.goal_x(), m.goal_y()}});
    ++kept;
    return true;
  });
  if (rejected) *rejected = bad;
  FIREFLEET_THROW_UNLESS(kept > 0, "episode ", episode, " has no valid robot pose in the recording (",
                         bad, " outside the arena or malformed)");
  // Best-effort samples from one writer arrive in order; a recording of a replay may not.
  for (auto& track : v.robots) {
    std::stable_sort(track.begin(), track.end(), [](const RobotSample& a, const RobotSample& b) {
      return a.stamp_s < b.stamp_s;
    });
  }
  v.Validate();
  return v;
}

}  // namespace firefleet::viz
