// What a picture of an episode needs, whatever produced the episode (the in-process simulator,
// a launch run or a recording): forest snapshots stamped with the agent step at which they
// became current, and every agent's pose at every step.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "runtime/core/forest.h"
#include "runtime/core/geometry.h"
#include "runtime/core/simulator.h"
#include "runtime/core/terrain.h"
#include "runtime/core/world.h"

namespace firefleet::viz {

// The lattice after `t` model updates, current from agent step `tau` on.
struct ForestSnapshot {
  std::int64_t tau = 0;
  int t = 0;
  std::vector<core::Tree> cells;  // row-major, height * width, row 0 at the top
};

struct EpisodeView {
  int height = 0;
  int width = 0;
  core::Vec2i station{5, 5};  // agent frame (x = col + 1, y = height - row)
  bool has_station = true;
  std::vector<ForestSnapshot> forests;          // in tau order; forests[0] is the start
  std::vector<std::vector<core::Vec2i>> poses;  // poses[tau][agent], agent frame; may be empty
  std::string title;                            // shown in the header strip
  // The world's wind (an arrow in the key when wind_speed > 0), terrain (contour lines on the
  // cell edges) and number of ignitions (K > 1: every initial block outlined). Defaults: none.
  double wind_speed = 0.0;      // m/s
  double wind_direction = 0.0;  // degrees, where it blows to, agent frame (0 = +x, 90 = +y)
  std::shared_ptr<const core::Terrain> terrain;
  int ignitions = 1;

  // Throws firefleet::Error naming the first inconsistency (sizes, order, cell codes).
  void Validate() const;
  // The last agent step the view knows of (the larger of the last pose and the last snapshot).
  std::int64_t final_tau() const;
  // Agent steps per model update: the tau between the first two snapshots (1 with fewer).
  int steps_per_update() const;
  // Agents in the view (the size of the first pose vector; 0 without poses).
  int agents() const { return poses.empty() ? 0 : static_cast<int>(poses.front().size()); }
  // The snapshot current at step `tau`: the last one with snapshot.tau <= tau.
  const ForestSnapshot& ForestAt(std::int64_t tau) const;
  // The agents' poses at step `tau` (the last known poses past the end); empty without poses.
  const std::vector<core::Vec2i>& PosesAt(std::int64_t tau) const;
};

// The header's title of an episode, the same for an in-process run and its recording:
// "madqn, 10 UAVs, seed 3, forest 50x50, fire 4x4" (`run` is "seed 3" or "episode 0"; policy
// "none" or no agents: "no UAVs, ..."; fires <= 0: no fire part).
std::string SettingsTitle(const std::string& policy, int agents, const std::string& run,
                          int height, int width, int fires);
// The side F of the centred F x F initial fire of `forest`: the rounded root of its burning
// cells.
int InitialFireSide(const ForestSnapshot& forest);

// The view of an in-process episode: the trace's frame t is current from step t * u_limit.
EpisodeView ViewOfTrace(const core::EpisodeTrace& trace, int u_limit);
// Sets the view's wind, terrain and ignitions from the world the episode ran in.
void ShowWorld(const core::WorldConfig& world, EpisodeView& view);

}  // namespace firefleet::viz
