#include "tools/viz/episode_view.h"

#include <algorithm>
#include <cmath>

#include "runtime/core/check.h"

namespace firefleet::viz {

void EpisodeView::Validate() const {
  FIREFLEET_THROW_UNLESS(height >= 1 && width >= 1 && height <= 4096 && width <= 4096,
                         "episode lattice must be 1..4096 cells per side, got ", height, " x ",
                         width);
  FIREFLEET_THROW_UNLESS(!forests.empty(), "episode has no forest frame");
  const size_t cells = static_cast<size_t>(height) * width;
  for (size_t i = 0; i < forests.size(); ++i) {
    const ForestSnapshot& s = forests[i];
    FIREFLEET_THROW_UNLESS(s.cells.size() == cells, "forest frame ", i, " has ", s.cells.size(),
                           " cells, expected ", cells);
    FIREFLEET_THROW_UNLESS(i == 0 || s.tau >= forests[i - 1].tau, "forest frame ", i,
                           " (tau ", s.tau, ") is older than the frame before it");
    for (core::Tree c : s.cells) {
      FIREFLEET_THROW_UNLESS(static_cast<int>(c) <= 2, "forest frame ", i, " has cell code ",
                             static_cast<int>(c));
    }
  }
  for (size_t tau = 0; tau < poses.size(); ++tau) {
    FIREFLEET_THROW_UNLESS(poses[tau].size() == poses.front().size(), "poses at tau ", tau,
                           " list ", poses[tau].size(), " agents, expected ",
                           poses.front().size());
  }
}

std::string SettingsTitle(const std::string& policy, int agents, const std::string& run,
                          int height, int width, int fires) {
  std::string t = agents > 0 && policy != "none"
                      ? policy + ", " + std::to_string(agents) + " UAVs, " + run
                      : "no UAVs, " + run;
  t += ", forest " + std::to_string(height) + "x" + std::to_string(width);
  if (fires > 0) t += ", fire " + std::to_string(fires) + "x" + std::to_string(fires);
  return t;
}

int InitialFireSide(const ForestSnapshot& forest) {
  const auto burning = std::count(forest.cells.begin(), forest.cells.end(), core::Tree::kOnFire);
  return static_cast<int>(std::lround(std::sqrt(static_cast<double>(burning))));
}

int EpisodeView::steps_per_update() const {
  if (forests.size() < 2) return 1;
  return static_cast<int>(std::max<std::int64_t>(1, forests[1].tau - forests[0].tau));
}

std::int64_t EpisodeView::final_tau() const {
  std::int64_t last = poses.empty() ? 0 : static_cast<std::int64_t>(poses.size()) - 1;
  if (!forests.empty()) last = std::max(last, forests.back().tau);
  return last;
}

const ForestSnapshot& EpisodeView::ForestAt(std::int64_t tau) const {
  // The first snapshot newer than tau, then one back.
  auto it = std::upper_bound(forests.begin(), forests.end(), tau,
                             [](std::int64_t v, const ForestSnapshot& s) { return v < s.tau; });
  if (it == forests.begin()) return forests.front();
  return *(it - 1);
}

const std::vector<core::Vec2i>& EpisodeView::PosesAt(std::int64_t tau) const {
  static const std::vector<core::Vec2i> kNone;
  if (poses.empty()) return kNone;
  const std::int64_t i = std::clamp<std::int64_t>(tau, 0, static_cast<std::int64_t>(poses.size()) - 1);
  return poses[static_cast<size_t>(i)];
}

void ShowWorld(const core::WorldConfig& world, EpisodeView& view) {
  view.wind_speed = world.forest.wind_speed;
  view.wind_direction = world.forest.wind_direction;
  view.terrain = world.forest.terrain;
  view.ignitions = world.initial_fire.empty() ? world.ignitions : 1;
}

EpisodeView ViewOfTrace(const core::EpisodeTrace& trace, int u_limit) {
  FIREFLEET_THROW_UNLESS(u_limit >= 1, "u_limit must be >= 1, got ", u_limit);
  EpisodeView v;
  v.height = trace.height;
  v.width = trace.width;
  v.station = trace.station;
  v.forests.reserve(trace.frames.size());
  for (size_t t = 0; t < trace.frames.size(); ++t) {
    v.forests.push_back({static_cast<std::int64_t>(t) * u_limit, static_cast<int>(t),
                         trace.frames[t]});
  }
  // An episode without agents still has one (empty) pose vector: keep none instead.
  if (!trace.poses.empty() && !trace.poses.front().empty()) v.poses = trace.poses;
  v.Validate();
  return v;
}

}  // namespace firefleet::viz
