// Test helper: a recording made without any DDS process, from an in-process episode, with the
// samples fire_server, the agents and the station would publish (same types, same topics).
#pragma once

#include <cstdint>
#include <string>

#include "runtime/core/simulator.h"
#include "tools/viz/episode_view.h"

namespace firefleet::viz::testing {

struct SyntheticRun {
  EpisodeView view;  // the in-process episode, as render draws it directly
  core::EpisodeResult result;
  std::int64_t samples = 0;
};

// Runs `config` with the heuristic for `seed` and writes a recording at `path`: per step a tick,
// one camera image, beacon and status per agent; a forest frame per model update; the station
// info first and the result (last = true) at the end. Sample times are tau * step_ns.
SyntheticRun WriteSyntheticRecording(const std::string& path, const core::WorldConfig& config,
                                     std::uint64_t seed, std::int64_t step_ns);

}  // namespace firefleet::viz::testing
