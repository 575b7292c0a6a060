// The world side of a run (what fire_server owns): the forest, its generator, the clock and the
// true agent poses. Agents change it only through Decisions, one per agent per step.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "runtime/core/bounds.h"
#include "runtime/core/brain.h"
#include "runtime/core/camera_image.h"
#include "runtime/core/forest.h"
#include "runtime/core/rng.h"

namespace firefleet::core {

// How the agents' starts are drawn when WorldConfig::starts is empty.
enum class StartMode {
  kReference,  // SPEC §2: x and y each s + p (made for 50 x 50)
  kUniform,    // every agent uniformly on a forest cell: x in 1..W, y in 1..H (agent frame)
};
// "reference" | "uniform"; throws firefleet::Error otherwise.
StartMode ParseStartMode(const std::string& name);
const char* StartModeName(StartMode mode);

struct WorldConfig {
  ForestParams forest;
  int fires = 4;                   // centred F x F initial block, used when initial_fire is empty
  // Number of F x F initial blocks (with `fires`, not with initial_fire): 1 = the centred block
  // (SPEC §1); K > 1 = K non-overlapping blocks at places drawn from the world's generator
  // (PlaceIgnitions), before the agents' starts.
  int ignitions = 1;
  std::vector<Cell> initial_fire;  // explicit initial fire (overrides `fires`)
  int agents = 10;                 // C
  int capacity = 0;                // retardant capacity d; 0 = unlimited
  RefillMode refill = RefillMode::kStation;
  int u_limit = 6;                 // agent steps per model update
  int camera_h = 3;
  int camera_w = 3;
  Vec2i station{5, 5};             // base station cell, agent frame
  int t_limit = 0;                 // stop after this many model updates; 0 = run until no fire
  int t_max = 100000;              // hard safety cap on model updates (e.g. beta = 1)
  std::vector<Vec2i> starts;       // explicit initial agent positions; empty = drawn (start_mode)
  StartMode start_mode = StartMode::kReference;
  Bounds bounds = Bounds::kNone;   // where the agents may go (AllowedFrame); kNone = SPEC §2

  // Throws firefleet::Error naming the first bad value.
  void Validate() const;
  // The initial fire cells of a single-ignition config (initial_fire, else the centred block).
  // With ignitions > 1 the cells depend on the seed: World::initial_fire().
  std::vector<Cell> InitialFire() const;
  // The frame the agents' brains keep them in: AllowedFrame(bounds, height, width).
  Frame AllowedFrame() const;
};

// Reference random start (SPEC §2): x and y each s + p, s uniform in {8, 24, 40}, p in {-8..8}.
Vec2i ReferenceStart(Rng& rng);
// Uniform start on the forest (StartMode::kUniform).
Vec2i UniformStart(Rng& rng, int height, int width);

// K non-overlapping F x F blocks inside an H x W forest, drawn from `rng`: each block's top-left
// corner uniformly among the corners whose block overlaps no earlier one; if none is left (the
// blocks jammed), all K are placed instead on K distinct tiles, drawn uniformly, of the
// floor(H/F) x floor(W/F) tiling centred in the forest. Cells block by block, each row-major.
// Throws firefleet::Error when K exceeds the number of tiles.
std::vector<Cell> PlaceIgnitions(int height, int width, int f, int k, Rng& rng);
// The number of disjoint F x F tiles that fit: floor(H/F) * floor(W/F), the most ignitions.
long long MaxIgnitions(int height, int width, int f);

// The fire alert: mean agent-frame position of the initially burning trees.
Vec2d FireCentre(int height, std::span<const Cell> fire);

class World {
 public:
  // Draws the agents' starts (unless given) and then runs the forest from the same generator.
  World(const WorldConfig& config, std::uint64_t seed);

  const WorldConfig& config() const { return config_; }
  const Forest& forest() const { return forest_; }
  // The initial fire of this episode (for ignitions > 1, the drawn blocks).
  std::span<const Cell> initial_fire() const { return initial_fire_; }
  Vec2d q_fire() const { return q_fire_; }
  int num_agents() const { return static_cast<int>(poses_.size()); }
  std::span<const Vec2i> poses() const { return poses_; }
  Vec2i pose(int k) const { return poses_[k]; }
  // The camera image of agent k at its current pose.
  Image Camera(int k) const;
  void CameraInto(int k, Image& out) const {
    TakeImageInto(forest_, poses_[k], config_.camera_h, config_.camera_w, out);
  }

  int t() const { return forest_.t(); }         // model updates so far
  std::int64_t tau() const { return tau_; }     // agent steps so far
  // True when no tree burns or a model-update limit is reached.
  bool Done() const;
  // True when the run stopped at t_limit / t_max with trees still burning.
  bool Truncated() const { return forest_.HasFire() && Done(); }

  // One agent step: every agent moves at once, drops are recorded, emptied agents go to the
  // station; after every u_limit steps the forest takes one model update. Returns true when a
  // model update happened. decisions.size() must equal num_agents().
  bool Step(std::span<const Decision> decisions);

  // Where Step(decisions) would put agent k: the station if the decision flies it there, else
  // its pose plus the move (the cell a tracked robot is commanded to).
  Vec2i Target(int k, const Decision& d) const {
    return d.to_station ? config_.station : poses_[k] + Delta(d.move);
  }
  // Tracked step (fire_server --poses tracked): as Step(decisions), but agent k ends in
  // final_cells[k], the cell its tracked pose lies in. A robot that arrived (final cell ==
  // Target) drops as Step does; a late one does not drop (it never got over the tree).
  // With every robot arrived this is exactly Step(decisions).
  bool Step(std::span<const Decision> decisions, std::span<const Vec2i> final_cells);

  // Retardant drops that landed on a burning tree, over the whole run.
  std::int64_t drops() const { return drops_; }

  // Checkpoint access (fire_server restart).
  Rng& rng() { return rng_; }
  const Rng& rng() const { return rng_; }
  Forest& mutable_forest() { return forest_; }
  void Restore(std::int64_t tau, std::span<const Vec2i> poses, std::int64_t drops = 0);

 private:
  // The clock's tick after the agents moved: a model update every u_limit steps.
  bool EndStep();

  WorldConfig config_;
  Rng rng_;
  std::vector<Cell> initial_fire_;  // drawn from rng_ before the forest is built
  Forest forest_;
  Vec2d q_fire_;
  std::vector<Vec2i> poses_;
  std::int64_t tau_ = 0;
  std::int64_t drops_ = 0;
};

}  // namespace firefleet::core
