// What `firefleet monitor` knows about a running deployment, updated from the samples it takes
// off the wire, and the text screen it draws from that: the lattice with the agents, each agent's
// tank and state, steps per second, who is alive and message-loss counters; with robots
// (uav_agent --vehicle), one line per robot with its tracked pose in metres.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "runtime/dds/topics.h"

namespace firefleet::viz {

struct MonitorOptions {
  bool colour = true;     // ANSI colours (off when stdout is not a terminal)
  int max_rows = 50;      // the lattice is shrunk (worst state per block) to fit this many rows
  double alive_s = 3.0;   // a node is alive when it published within this many seconds
};

class MonitorState {
 public:
  explicit MonitorState(const MonitorOptions& options) : options_(options) {}

  // Feeds one sample of topic `topic` (an index of AllTopics()) received at `now_s` seconds
  // (any monotonic clock). Bytes that do not decode are counted, never trusted.
  void OnSample(int topic, const std::vector<std::uint8_t>& cdr, double now_s);
  // Matched writers per topic, as the DDS readers report them (shown beside the counters).
  void SetMatched(int topic, int writers);
  // Samples the tap dropped because they did not come from the topic's owner (TopicTap).
  void SetNotOwner(long long n) { not_owner_ = n; }

  // The screen at `now_s`: lines of text, with ANSI colour codes when options.colour.
  std::string Screen(double now_s) const;

  // Counters, for tests and the final summary.
  std::int64_t samples(int topic) const;
  std::int64_t undecodable() const { return undecodable_; }
  std::int64_t beacon_gaps() const;
  std::int64_t camera_gaps() const;
  std::int64_t tick_gaps() const { return tick_gaps_; }
  int agents_seen() const { return static_cast<int>(agents_.size()); }
  int robots_seen() const;

 private:
  struct Agent {
    std::optional<msg::AgentStatus> status;
    double status_at = -1;
    std::int64_t beacon_tau = -1;
    double beacon_at = -1;
    std::int64_t beacon_gaps = 0;
    std::int64_t camera_tau = -1;
    std::int64_t camera_gaps = 0;
    int x = 0, y = 0;  // true pose from the camera image
    bool has_pose = false;
    std::optional<msg::RobotPose> robot;  // the newest tracked pose (firefleet/robot/pose)
    double robot_at = -1;
  };
  bool Alive(double at, double now_s) const { return at >= 0 && now_s - at <= options_.alive_s; }

  MonitorOptions options_;
  std::map<int, Agent> agents_;
  std::optional<msg::WorldTick> tick_;
  double tick_at_ = -1;
  std::optional<msg::ForestFrame> forest_;
  std::optional<msg::EpisodeResult> result_;
  std::optional<msg::StationInfo> station_;
  double station_at_ = -1;
  std::int64_t tick_gaps_ = 0;
  std::int64_t undecodable_ = 0;
  long long not_owner_ = 0;
  std::vector<std::int64_t> samples_;
  std::vector<int> matched_;
  // Steps per second over a sliding window of (time, tau) pairs.
  std::vector<std::pair<double, std::int64_t>> rate_;
};

}  // namespace firefleet::viz
