// Helpers for building small, hand-made worlds in tests.
#pragma once

#include <string>
#include <vector>

#include "runtime/core/bounds.h"
#include "runtime/core/camera_image.h"
#include "runtime/core/forest.h"
#include "runtime/core/policy.h"
#include "runtime/core/simulator.h"
#include "runtime/core/world.h"

namespace firefleet::core::testing {

// A forest drawn as text, one string per row (top row first): '.' healthy, 'F' on fire,
// 'B' burnt.
inline Forest ForestFromRows(const std::vector<std::string>& rows, double p_spread = 0.2763,
                             double beta = 0.9048, double delta_beta = 0.54289) {
  ForestParams params;
  params.height = static_cast<int>(rows.size());
  params.width = static_cast<int>(rows.at(0).size());
  params.p_spread = p_spread;
  params.beta = beta;
  params.delta_beta = delta_beta;
  std::vector<Tree> cells;
  for (const std::string& row : rows) {
    for (const char ch : row) {
      cells.push_back(ch == 'F' ? Tree::kOnFire : ch == 'B' ? Tree::kBurnt : Tree::kHealthy);
    }
  }
  Forest forest(params, {});
  forest.Restore(cells, 0);
  return forest;
}

// A 3 x 3 image from three strings (top row first), same letters as ForestFromRows.
inline Image ImageFromRows(const std::vector<std::string>& rows) {
  Image img;
  img.h = 3;
  img.w = 3;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const char ch = rows.at(r).at(c);
      img.pixels[r * 3 + c] =
          ch == 'F' ? Tree::kOnFire : ch == 'B' ? Tree::kBurnt : Tree::kHealthy;
    }
  }
  return img;
}

// The paper's hardware configuration (docs/results.md): 4 agents on a 10 x 10 forest with an
// F x F fire, u_limit 2, uniform starts, and the given bounds.
inline WorldConfig HardwareWorld(int fires, Bounds bounds = Bounds::kNone) {
  WorldConfig c;
  c.forest.height = c.forest.width = 10;
  c.agents = 4;
  c.u_limit = 2;
  c.start_mode = StartMode::kUniform;
  c.fires = fires;
  c.bounds = bounds;
  return c;
}

// One episode of `config` stepped as RunEpisode steps it: its result, and how many agent-steps
// ended with the agent outside `frame`.
struct FrameCount {
  EpisodeResult result;
  int outside = 0;
};
inline FrameCount CountOutside(const WorldConfig& config, std::uint64_t seed, Policy& policy,
                               const Frame& frame) {
  Simulation sim(config, seed);
  MoveChooser chooser;
  std::vector<Move> moves;
  FrameCount count;
  while (!sim.Done()) {
    chooser.Choose(sim.Sense(policy.needs_interval_memory()), policy, moves);
    sim.Act(moves);
    for (const Vec2i p : sim.world().poses()) count.outside += frame.Contains(p) ? 0 : 1;
  }
  count.result = sim.Result();
  return count;
}

// Over seeds [0, episodes): the agent-steps outside config.AllowedFrame() with config's bounds,
// and (as `unbounded`) the agent-steps outside that same frame with bounds none. Every bounded
// episode must equal RunEpisode's (a failure is added to `mismatches`).
struct BoundsCheck {
  int outside = 0;
  int unbounded = 0;
  int mismatches = 0;
};
inline BoundsCheck CheckBounds(const WorldConfig& config, int episodes, Policy& policy) {
  WorldConfig free = config;
  free.bounds = Bounds::kNone;
  const Frame frame = config.AllowedFrame();
  BoundsCheck check;
  for (int seed = 0; seed < episodes; ++seed) {
    const FrameCount bounded = CountOutside(config, seed, policy, frame);
    check.outside += bounded.outside;
    check.unbounded += CountOutside(free, seed, policy, frame).outside;
    if (bounded.result.forest_digest != RunEpisode(config, seed, &policy).forest_digest) {
      ++check.mismatches;
    }
  }
  return check;
}

}  // namespace firefleet::core::testing
