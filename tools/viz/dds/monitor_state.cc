#include "tools/viz/dds/monitor_state.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "runtime/dds/convert.h"
#include "tools/viz/dds/topic_bridge.h"

namespace firefleet::viz {
namespace {

const char* kReset = "\033[0m";
const char* kGreen = "\033[32m";
const char* kRed = "\033[1;31m";
const char* kGrey = "\033[90m";
const char* kBold = "\033[1;36m";

std::string Format(const char* fmt, auto... args) {
  char b[512];
  std::snprintf(b, sizeof(b), fmt, args...);
  return b;
}

}  // namespace

void MonitorState::SetMatched(int topic, int writers) {
  if (topic < 0) return;
  if (matched_.size() <= static_cast<size_t>(topic)) matched_.resize(topic + 1, 0);
  matched_[topic] = writers;
}

std::int64_t MonitorState::samples(int topic) const {
  return topic >= 0 && static_cast<size_t>(topic) < samples_.size() ? samples_[topic] : 0;
}

std::int64_t MonitorState::beacon_gaps() const {
  std::int64_t n = 0;
  for (const auto& [id, a] : agents_) n += a.beacon_gaps;
  return n;
}

int MonitorState::robots_seen() const {
  int n = 0;
  for (const auto& [id, a] : agents_) n += a.robot.has_value();
  return n;
}

std::int64_t MonitorState::camera_gaps() const {
  std::int64_t n = 0;
  for (const auto& [id, a] : agents_) n += a.camera_gaps;
  return n;
}

void MonitorState::OnSample(int topic, const std::vector<std::uint8_t>& cdr, double now_s) {
  if (topic < 0 || topic >= static_cast<int>(AllTopics().size())) return;
  if (samples_.size() <= static_cast<size_t>(topic)) samples_.resize(topic + 1, 0);
  ++samples_[topic];
  const std::string& name = AllTopics()[topic].name;
  auto agent_of = [&](std::uint32_t id) -> Agent* {
    if (id >= static_cast<std::uint32_t>(dds::kMaxAgents)) return nullptr;
    return &agents_[static_cast<int>(id)];
  };
  bool ok = true;
  if (name == dds::kTickTopic) {
    msg::WorldTick m;
    ok = DecodeSample(cdr, &m);
    if (ok) {
      if (tick_ && tick_->episode() == m.episode() && m.tau() > tick_->tau() + 1) {
        tick_gaps_ += m.tau() - tick_->tau() - 1;
      }
      if (!tick_ || tick_->episode() != m.episode()) rate_.clear();
      tick_ = m;
      tick_at_ = now_s;
      rate_.emplace_back(now_s, m.tau());
      while (rate_.size() > 2 && now_s - rate_.front().first > 2.0) rate_.erase(rate_.begin());
    }
  } else if (name == dds::kForestTopic) {
    msg::ForestFrame m;
    ok = DecodeSample(cdr, &m) &&
         m.cells().size() == static_cast<size_t>(m.height()) * m.width();
    if (ok) forest_ = std::move(m);
  } else if (name == dds::kResultTopic) {
    msg::EpisodeResult m;
    ok = DecodeSample(cdr, &m);
    if (ok) result_ = m;
  } else if (name == dds::kCameraTopic) {
    msg::CameraImage m;
    ok = DecodeSample(cdr, &m);
    if (Agent* a = ok ? agent_of(m.agent_id()) : nullptr) {
      if (a->camera_tau >= 0 && m.tau() > a->camera_tau + 1) a->camera_gaps += m.tau() - a->camera_tau - 1;
      a->camera_tau = m.tau();
      a->x = m.x();
      a->y = m.y();
      a->has_pose = true;
    }
  } else if (name == dds::kBeaconTopic) {
    msg::Beacon m;
    ok = DecodeSample(cdr, &m);
    if (Agent* a = ok ? agent_of(m.agent_id()) : nullptr) {
      // Beacons are repeated while an agent waits; only skipped steps count as lost.
      if (a->beacon_tau >= 0 && m.tau() > a->beacon_tau + 1) a->beacon_gaps += m.tau() - a->beacon_tau - 1;
      a->beacon_tau = m.tau();
      a->beacon_at = now_s;
    }
  } else if (name == dds::kStatusTopic) {
    msg::AgentStatus m;
    ok = DecodeSample(cdr, &m);
    if (Agent* a = ok ? agent_of(m.agent_id()) : nullptr) {
      a->status = m;
      a->status_at = now_s;
    }
  } else if (name == dds::kPoseTopic) {
    msg::RobotPose m;
    // Only finite numbers are shown; the arena bounds are the tracker's business.
    ok = DecodeSample(cdr, &m) && std::isfinite(m.x()) && std::isfinite(m.y()) &&
         std::isfinite(m.theta()) && std::isfinite(m.odometry_m()) && std::isfinite(m.stamp_s());
    if (Agent* a = ok ? agent_of(m.agent_id()) : nullptr) {
      // Best effort may reorder across restarts; keep the newest step of the newest episode.
      if (!a->robot || m.episode() != a->robot->episode() || m.step() >= a->robot->step()) {
        a->robot = m;
      }
      a->robot_at = now_s;
    }
  } else if (name == dds::kStationInfoTopic) {
    msg::StationInfo m;
    ok = DecodeSample(cdr, &m);
    if (ok) {
      station_ = m;
      station_at_ = now_s;
    }
  }
  if (!ok) ++undecodable_;
}

std::string MonitorState::Screen(double now_s) const {
  const bool c = options_.colour;
  auto paint = [&](const char* colour, const std::string& s) {
    return c ? std::string(colour) + s + kReset : s;
  };
  std::string out;
  // Header: clock and rate.
  double rate = 0.0;
  if (rate_.size() >= 2 && rate_.back().first > rate_.front().first) {
    rate = (rate_.back().second - rate_.front().second) / (rate_.back().first - rate_.front().first);
  }
  if (tick_) {
    out += Format("episode %u  t %d  tau %lld  steps/s %.1f  agents %d  healthy %d  on fire %d  "
                  "burnt %d\n",
                  tick_->episode(), tick_->t(), static_cast<long long>(tick_->tau()), rate,
                  tick_->agents(), tick_->healthy(), tick_->on_fire(), tick_->burnt());
  } else {
    out += "waiting for fire_server (no world tick yet)\n";
  }
  out += Format("fire_server %s   base_station %s\n",
                Alive(tick_at_, now_s) ? "alive" : "silent",
                station_ ? (Format("at (%d,%d) stock %d grants %u", station_->x(), station_->y(),
                                   station_->stock(), station_->grants()))
                               .c_str()
                         : "unseen");

  // Lattice: one character per block of cells (the worst state in it), agents by id.
  if (forest_) {
    const int h = forest_->height(), w = forest_->width();
    const int k = std::max(1, (h + options_.max_rows - 1) / std::max(1, options_.max_rows));
    const int rows = (h + k - 1) / k, cols = (w + k - 1) / k;
    std::vector<std::string> grid(rows, std::string(cols, '.'));
    std::vector<std::vector<int>> code(rows, std::vector<int>(cols, 0));
    for (int r = 0; r < h; ++r) {
      for (int col = 0; col < w; ++col) {
        const int v = forest_->cells()[static_cast<size_t>(r) * w + col];
        int& cell = code[r / k][col / k];
        // Fire shows over burnt over healthy.
        if (v == 1 || (v == 2 && cell == 0)) cell = v;
      }
    }
    std::vector<std::vector<int>> agent_at(rows, std::vector<int>(cols, -1));
    for (const auto& [id, a] : agents_) {
      if (!a.has_pose) continue;
      const int r = (h - a.y), col = a.x - 1;  // agent frame -> lattice
      if (r < 0 || r >= h || col < 0 || col >= w) continue;
      agent_at[r / k][col / k] = id;
    }
    out += Format("forest t %d (%d x %d%s)   . healthy  * on fire  # burnt  digits: agents (id mod 10)\n",
                  forest_->t(), h, w, k > 1 ? Format(", 1 char = %d x %d cells", k, k).c_str() : "");
    for (int r = 0; r < rows; ++r) {
      std::string line;
      for (int col = 0; col < cols; ++col) {
        if (agent_at[r][col] >= 0) {
          line += paint(kBold, std::string(1, static_cast<char>('0' + agent_at[r][col] % 10)));
        } else if (code[r][col] == 1) {
          line += paint(kRed, "*");
        } else if (code[r][col] == 2) {
          line += paint(kGrey, "#");
        } else {
          line += paint(kGreen, ".");
        }
      }
      out += line + "\n";
    }
  } else {
    out += "no forest frame yet\n";
  }

  // Agents.
  out += "agent  pos          tank   c  refill  nearest  ready  rejected  policy     state\n";
  for (const auto& [id, a] : agents_) {
    const bool alive = Alive(std::max(a.status_at, a.beacon_at), now_s);
    std::string tank = "?", mem = "?", refill = "?", nearest = "?", ready = "?", rejected = "?",
                policy = "?";
    if (a.status) {
      const msg::AgentStatus& s = *a.status;
      tank = s.tank() < 0 ? "inf" : std::to_string(s.tank());
      mem = s.memory() ? "1" : "0";
      refill = s.needs_refill() ? "wait" : "-";
      nearest = s.nearest_id() < 0 ? "-" : std::to_string(s.nearest_id());
      ready = s.ready() ? "yes" : "no";
      rejected = std::to_string(s.rejected());
      policy = s.policy();
    }
    const std::string pos = a.has_pose ? Format("(%d,%d)", a.x, a.y) : "?";
    out += Format("%5d  %-11s  %5s  %s  %-6s  %-7s  %-5s  %8s  %-9s  ", id, pos.c_str(),
                  tank.c_str(), mem.c_str(), refill.c_str(), nearest.c_str(), ready.c_str(),
                  rejected.c_str(), policy.c_str());
    out += alive ? paint(kGreen, "alive") : paint(kRed, "silent");
    out += "\n";
  }
  if (agents_.empty()) out += "  (no agent seen yet)\n";

  // Robots: the newest tracked pose of each, in metres of the arena frame.
  if (robots_seen() > 0) {
    out += "robot   x (m)   y (m)  theta (deg)  odom (m)  goal       sim (s)   tau  state\n";
    for (const auto& [id, a] : agents_) {
      if (!a.robot) continue;
      const msg::RobotPose& p = *a.robot;
      const std::string goal =
          p.has_goal() ? Format("(%d,%d)", p.goal_x(), p.goal_y()) : std::string("-");
      const double deg = std::remainder(p.theta(), 2 * M_PI) * 180.0 / M_PI;
      out += Format("%5d  %6.3f  %6.3f  %11.1f  %8.2f  %-9s  %7.2f  %4lld  ", id, p.x(), p.y(),
                    deg, p.odometry_m(), goal.c_str(), p.stamp_s(),
                    static_cast<long long>(p.tau()));
      out += Alive(a.robot_at, now_s) ? paint(kGreen, "alive") : paint(kRed, "silent");
      out += "\n";
    }
  }

  // Loss counters and traffic.
  out += Format("loss: ticks skipped %lld  camera steps skipped %lld  beacon steps skipped %lld  "
                "undecodable %lld",
                static_cast<long long>(tick_gaps_), static_cast<long long>(camera_gaps()),
                static_cast<long long>(beacon_gaps()), static_cast<long long>(undecodable_));
  if (not_owner_ > 0) out += Format("  not from the owner %lld", not_owner_);
  if (result_) {
    out += Format("  server rejected %u  missed commands %u", result_->rejected(),
                  result_->missed_commands());
  }
  out += "\n";
  if (result_) {
    out += Format("result: episode %u  seed %llu  f %.4f  t_final %d  digest %s%s\n",
                  result_->episode(), static_cast<unsigned long long>(result_->seed()),
                  result_->f(), result_->t_final(), result_->forest_digest().c_str(),
                  result_->last() ? "  (last)" : "");
  }
  std::string traffic = "samples:";
  for (size_t i = 0; i < samples_.size(); ++i) {
    if (samples_[i] == 0) continue;
    const std::string& n = AllTopics()[i].name;
    traffic += " " + n.substr(n.find('/') + 1) + "=" + std::to_string(samples_[i]);
    if (i < matched_.size()) traffic += "(" + std::to_string(matched_[i]) + "w)";
  }
  out += traffic + "\n";
  return out;
}

}  // namespace firefleet::viz
