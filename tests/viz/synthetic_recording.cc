#include "tests/viz/synthetic_recording.h"

#include <cmath>
#include <cstdio>

#include "runtime/dds/topics.h"
#include "tools/viz/dds/topic_bridge.h"
#include "tools/viz/projector.h"
#include "tools/viz/recording.h"

namespace firefleet::viz::testing {

SyntheticRun WriteSyntheticRecording(const std::string& path, const core::WorldConfig& config,
                                     std::uint64_t seed, std::int64_t step_ns,
                                     const core::robots::Arena* arena, int control_steps) {
  SyntheticRun run;
  core::HeuristicPolicy policy;
  core::EpisodeTrace trace;
  run.result = core::RunEpisode(config, seed, &policy, &trace);
  run.view = ViewOfTrace(trace, config.u_limit);
  run.view.title = SettingsTitle("heuristic", config.agents, "seed " + std::to_string(seed),
                                 config.forest.height, config.forest.width, config.fires);

  RecordingWriter w(path, {{"source", "synthetic test recording"}}, /*overwrite=*/true);
  for (const TopicSpec& t : AllTopics()) w.AddTopic(t.name, t.type);
  auto put = [&](const char* topic, std::int64_t t_ns, const std::vector<std::uint8_t>& cdr) {
    w.Append(TopicIndex(topic), t_ns, nullptr, 0, cdr.data(), cdr.size());
    ++run.samples;
  };
  msg::StationInfo station;
  station.x(config.station.x);
  station.y(config.station.y);
  station.stock(-1);
  put(dds::kStationInfoTopic, 0, EncodeSample(station));
  auto frame = [&](int t) {
    msg::ForestFrame f;
    f.episode(0);
    f.t(t);
    f.tau(static_cast<std::int64_t>(t) * config.u_limit);
    f.height(static_cast<std::uint16_t>(trace.height));
    f.width(static_cast<std::uint16_t>(trace.width));
    std::vector<std::uint8_t> cells;
    for (core::Tree c : trace.frames[t]) cells.push_back(static_cast<std::uint8_t>(c));
    f.cells(cells);
    return EncodeSample(f);
  };
  put(dds::kForestTopic, 0, frame(0));
  const int side = trace.height;
  std::vector<double> odometry(config.agents, 0.0), heading(config.agents, 0.0);
  std::vector<core::Vec2d> previous(config.agents);
  // One robot pose of agent k at control step `step`, part way (`s` in [0, 1]) from a to b.
  auto pose = [&](int k, std::int64_t tau, std::int64_t step, core::Vec2i a, core::Vec2i b,
                  double s, std::int64_t t_ns) {
    const core::Vec2d m = AgentPointToMetres(*arena, side, {a.x + s * (b.x - a.x), a.y + s * (b.y - a.y)});
    if (step > 0) odometry[k] += std::hypot(m.x - previous[k].x, m.y - previous[k].y);
    if (!(a == b)) heading[k] = std::atan2(b.y - a.y, b.x - a.x);
    previous[k] = m;
    msg::RobotPose p;
    p.agent_id(k);
    p.episode(0);
    p.tau(tau);
    p.step(step);
    p.stamp_s(0.033 * step);
    p.x(m.x);
    p.y(m.y);
    p.theta(heading[k]);
    p.odometry_m(odometry[k]);
    p.goal_x(b.x);
    p.goal_y(b.y);
    p.has_goal(true);
    put(dds::kPoseTopic, t_ns, EncodeSample(p));
    ++run.poses;
  };
  for (size_t tau = 0; tau < trace.poses.size(); ++tau) {
    const std::int64_t t_ns = static_cast<std::int64_t>(tau) * step_ns;
    msg::WorldTick tick;
    tick.episode(0);
    tick.tau(static_cast<std::int64_t>(tau));
    tick.t(static_cast<int>(tau) / config.u_limit);
    tick.u_limit(config.u_limit);
    tick.agents(config.agents);
    put(dds::kTickTopic, t_ns, EncodeSample(tick));
    for (int k = 0; k < config.agents; ++k) {
      const core::Vec2i p = trace.poses[tau][k];
      msg::CameraImage cam;
      cam.agent_id(k);
      cam.episode(0);
      cam.tau(static_cast<std::int64_t>(tau));
      cam.x(p.x);
      cam.y(p.y);
      cam.h(3);
      cam.w(3);
      cam.pixels(std::vector<std::uint8_t>(9, 0));
      put(dds::kCameraTopic, t_ns, EncodeSample(cam));
      msg::Beacon b;
      b.agent_id(k);
      b.tau(static_cast<std::int64_t>(tau));
      b.x(p.x);
      b.y(p.y);
      put(dds::kBeaconTopic, t_ns, EncodeSample(b));
      msg::AgentStatus s;
      s.agent_id(k);
      s.tau(static_cast<std::int64_t>(tau));
      s.tank(-1);
      s.memory(tau > 10);
      s.ready(true);
      s.nearest_id(k == 0 ? 1 : 0);
      s.policy("heuristic");
      put(dds::kStatusTopic, t_ns, EncodeSample(s));
      if (arena && tau + 1 < trace.poses.size()) {
        for (int j = 0; j < control_steps; ++j) {
          pose(k, static_cast<std::int64_t>(tau), static_cast<std::int64_t>(tau) * control_steps + j,
               p, trace.poses[tau + 1][k], static_cast<double>(j) / control_steps, t_ns);
        }
      } else if (arena) {
        pose(k, static_cast<std::int64_t>(tau), static_cast<std::int64_t>(tau) * control_steps, p, p,
             0.0, t_ns);
      }
    }
    if (tau > 0 && tau % config.u_limit == 0) {
      const int t = static_cast<int>(tau) / config.u_limit;
      if (t < static_cast<int>(trace.frames.size())) put(dds::kForestTopic, t_ns, frame(t));
    }
  }
  msg::EpisodeResult r;
  r.episode(0);
  r.seed(seed);
  r.f(run.result.f);
  r.t_final(run.result.t_final);
  r.tau_final(run.result.tau_final);
  r.forest_digest(run.result.forest_digest);
  r.last(true);
  put(dds::kResultTopic, static_cast<std::int64_t>(trace.poses.size()) * step_ns, EncodeSample(r));
  w.Commit();
  return run;
}

}  // namespace firefleet::viz::testing
