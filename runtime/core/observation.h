// What one agent knows when it decides (SPEC §2): its camera image, the fire alert, the nearest
// agent's beacon and its memory; and the feature vector s the paper's network reads from it.
// Everything here works from the agent's own observation only; the world side (true poses,
// forest) lives in world.h.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "runtime/core/bounds.h"
#include "runtime/core/camera_image.h"
#include "runtime/core/geometry.h"
#include "runtime/core/nearest_agents.h"

namespace firefleet::core {

// Everything one agent knows when it decides at step tau.
struct Observation {
  int id = 0;
  Vec2i p;                        // own position, agent frame
  Image image;                    // taken at p before moving
  Vec2d q_fire;                   // fire alert: mean initial fire position
  std::optional<Beacon> nearest;  // nearest other agent, if any is heard
  bool memory = false;            // c, already updated from this image
  // Own tank (onboard state, filled by AgentBrain::Sense): units left, -1 = unlimited; capacity
  // d, 0 = unlimited. Read by the MADQN tank-economy action rule and the extended-tank layout.
  int tank = -1;
  int capacity = 0;
  // The agent step this observation belongs to (the camera's tau; -1 = unknown). With it the
  // AgentBrain knows where the current model-update interval began (SPEC §2: an update after
  // every u_limit steps, the first after the first u_limit steps).
  std::int64_t tau = -1;
  // Filled by AgentBrain::Sense(obs, heard): bit m set when the target cell of move m (index of
  // geometry.h's order) is a cell this agent or an agent it heard stood on after a step of the
  // current model-update interval. An agent that stands on a burning tree has dumped on it, so a
  // burning target with its bit set is already treated until the next update. Read by the MADQN
  // beacon-economy action rule; the features never use it.
  std::uint16_t treated = 0;
  // Filled by AgentBrain::Sense: bit m set when the target p + Delta(m) of move m (index of
  // geometry.h's order) lies in the allowed frame the brain was built with (--bounds); all nine
  // bits when the world is unbounded. Read by the MADQN policy (disallowed moves get Q = -inf).
  std::uint16_t allowed = kAllMovesMask;
  // The wind the agent was told with its world options (--wind-speed, --wind-direction; the same
  // for every agent and every step): (V cos theta, V sin theta) in m/s, agent frame (0 = +x,
  // 90 = +y). Filled by whoever builds the observation from its own WorldConfig (the in-process
  // Simulation, the uav_agent process); zero without wind. Read only by the extended-wind layout.
  Vec2d wind{0.0, 0.0};
};

// The wind vector of Observation::wind for a speed in m/s and a direction in degrees.
Vec2d WindVector(double speed, double direction_deg);

// Feature vector length for an h x w camera: h*w image codes, v (2), e (1), w (2).
constexpr int FeatureSize(int h, int w) { return h * w + 5; }
inline constexpr int kFeatureSize3x3 = FeatureSize(3, 3);

// Writes the feature vector s of SPEC §2 into `out` (FeatureSize(h, w) floats).
void MakeFeatures(const Observation& obs, std::span<float> out);

// v: the unit vector of p - q_fire rotated by -90 degrees, (dy, -dx).
Vec2d RotationVector(Vec2i p, Vec2d q_fire);
// e: 1 when this agent must yield to its nearest agent (its id is greater).
bool MustYield(const Observation& obs);

}  // namespace firefleet::core
