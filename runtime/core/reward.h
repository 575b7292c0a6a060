// The training reward of SPEC §3.
#pragma once

#include "runtime/core/forest.h"
#include "runtime/core/geometry.h"
#include "runtime/core/observation.h"

namespace firefleet::core {

// Training reward of SPEC §3 for an agent with c = true that takes `move` from `obs.p`. The
// target's own state is read from the image; its neighbours from `forest` at the same moment.
double Reward(const Observation& obs, Move move, const Forest& forest);

}  // namespace firefleet::core
