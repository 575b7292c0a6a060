// The in-process episode: a World plus one AgentBrain per agent, stepped exactly as the
// multi-process deployment steps them (so both give the same forest digest).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "runtime/core/brain.h"
#include "runtime/core/nearest_agents.h"
#include "runtime/core/observation.h"
#include "runtime/core/policy.h"
#include "runtime/core/world.h"

namespace firefleet::core {

struct EpisodeResult {
  std::uint64_t seed = 0;
  double f = 0.0;  // healthy fraction at the end
  int healthy = 0;
  int on_fire = 0;
  int burnt = 0;
  int t_final = 0;              // model updates
  std::int64_t tau_final = 0;   // agent steps
  std::int64_t drops = 0;       // effective retardant drops
  bool truncated = false;       // stopped at a model-update limit with trees burning
  std::string forest_digest;
  // Mean agent-frame position of the burnt trees at the end (BurntCentroid); none when no tree
  // burnt. The contract's `burnt_centroid`.
  std::optional<Vec2d> burnt_centroid;
};

// Outcome classes of SPEC §1.
enum class Outcome { kLoss, kLimited, kWin };
inline Outcome Classify(double f) {
  if (f <= 0.2) return Outcome::kLoss;
  if (f <= 0.8) return Outcome::kLimited;
  return Outcome::kWin;
}

// What happened, for pictures and replays: forest frames per model update, poses per step.
struct EpisodeTrace {
  int height = 0;
  int width = 0;
  Vec2i station;
  std::vector<std::vector<Tree>> frames;   // frames[t] = lattice after t updates
  std::vector<std::vector<Vec2i>> poses;   // poses[tau] = agent positions after tau steps
};

EpisodeResult ResultOf(const World& world, std::uint64_t seed);

class Simulation {
 public:
  Simulation(const WorldConfig& config, std::uint64_t seed);

  const World& world() const { return world_; }
  std::span<const AgentBrain> brains() const { return brains_; }
  bool Done() const { return world_.Done(); }

  // Phase 1 of a step: every agent's observation (camera, alert, nearest beacon, step tau), with
  // memory c updated from its image and the treated cells from all agents' beacons
  // (AgentBrain::Sense(obs, heard), as uav_agent does with the beacons it heard).
  // `interval_memory` false skips that memory (obs.treated stays 0): for policies that do not
  // read it (Policy::needs_interval_memory), the same moves without that cost. With it, each
  // brain is handed only the beacons it can remember (within u_limit + 1 cells), found on a grid
  // for fleets over 32: linear in the fleet size for a fleet of bounded density.
  const std::vector<Observation>& Sense(bool interval_memory = true);
  // Phase 2: the chosen move of every agent (moves.size() == agents); applies retardant, tank
  // and refill rules, then moves the world one step. Returns true on a model update.
  bool Act(std::span<const Move> moves);
  // Act() in two halves, for tracked runs (robots drive between them): Commit turns the moves
  // into every agent's decision (retardant, tank and refill rules; moves.size() == agents);
  // Apply moves the world one step with those decisions, each agent ending in final_cells[k]
  // (World::Step(decisions, final_cells); empty = the untracked World::Step), then grants the
  // refills. Returns true on a model update. Act(moves) == Commit(moves) + Apply({}).
  const std::vector<Decision>& Commit(std::span<const Move> moves);
  bool Apply(std::span<const Vec2i> final_cells);

  EpisodeResult Result() const { return ResultOf(world_, seed_); }

 private:
  std::uint64_t seed_;
  World world_;
  std::vector<AgentBrain> brains_;
  std::vector<Observation> obs_;
  std::vector<Beacon> beacons_;
  std::vector<std::optional<Beacon>> nearest_;
  NearestScratch nearest_scratch_;
  BeaconGrid memory_grid_;    // beacons by cell, for the interval memory of large fleets
  std::vector<Beacon> near_;  // the beacons within reach of one agent
  std::vector<Decision> decisions_;
};

// Chooses every agent's move: the approach rule while c is false, `policy` once c is true
// (a policy that reads_world() chooses for every agent). Scratch vectors are reused across calls.
class MoveChooser {
 public:
  void Choose(std::span<const Observation> obs, Policy& policy, std::vector<Move>& moves);

 private:
  std::vector<Observation> active_;
  std::vector<Move> active_moves_;
  std::vector<int> active_index_;
};

// Runs one episode to its end. `policy` may be null when there are no agents.
EpisodeResult RunEpisode(const WorldConfig& config, std::uint64_t seed, Policy* policy,
                         EpisodeTrace* trace = nullptr);

}  // namespace firefleet::core
