// What one UAV senses and how it decides (SPEC §2-3), one header per idea:
//   camera_image.h    the camera image and how it is taken of the forest;
//   nearest_agents.h  beacons and the nearest other agent;
//   bounds.h          where agents may go (--bounds);
//   observation.h     everything an agent knows at a step, and its feature vector;
//   heuristic.h       the approach rule and the paper's heuristic;
//   reward.h          the training reward;
//   cell_set.h        the cell set the brain remembers treated cells in;
//   brain.h           the onboard state (memory, tank, refill) and the step's decision.
// This header includes them all, for the code that uses most of them (the world, the trainer,
// the node command lines). New code includes the ones it uses.
#pragma once

#include "runtime/core/bounds.h"
#include "runtime/core/brain.h"
#include "runtime/core/camera_image.h"
#include "runtime/core/cell_set.h"
#include "runtime/core/heuristic.h"
#include "runtime/core/nearest_agents.h"
#include "runtime/core/observation.h"
#include "runtime/core/reward.h"
