// Feature layouts: how an agent's own Observation becomes the Q-network's input vector.
//
// Every layout is computed from the agent's own observation only (its camera image, the fire
// alert q_fire, its position, its nearest neighbour's beacon, its own tank and the wind of its
// world options), so a policy over any layout stays decentralised. The layout id is stored in
// model files (docs/model_format.md).
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "runtime/core/heuristic.h"
#include "runtime/core/observation.h"

namespace firefleet::learning {

enum class FeatureLayout : std::uint32_t {
  // SPEC §2: [image codes (h*w), v (2), e (1), w (2)]; 14 floats for a 3 x 3 camera.
  kPaper = 1,
  // firefleet's extension, h*w*2 + 17 floats (35 for 3 x 3):
  //   [is_fire (h*w), is_burnt (h*w)]  one-hot image (healthy = both 0)
  //   v (2), e (1), w (2)              as in kPaper
  //   d_j (2)                          (p_j - p) / 2, each clipped to [-1, 1] (0 without a beacon)
  //   r (1)                            |p - q_fire| / 25
  //   heuristic (9)                    one-hot of HeuristicMove(obs), the paper's rule
  kExtended = 2,
  // kExtended plus the agent's own tank (onboard state), h*w*2 + 19 floats (37 for 3 x 3):
  //   [kExtended (h*w*2 + 17)]
  //   limited (1)                      1 while the tank is finite, 0 when unlimited
  //   level (1)                        tank / capacity while finite, else 1
  kExtendedTank = 3,
  // kExtended plus the wind the agent was told (Observation::wind, from its world options),
  // h*w*2 + 19 floats (37 for 3 x 3):
  //   [kExtended (h*w*2 + 17)]
  //   wind (2)                         (V / 10) cos theta, (V / 10) sin theta (agent frame)
  kExtendedWind = 4,
};

// "paper", "extended", "extended-tank" or "extended-wind".
const char* FeatureLayoutName(FeatureLayout layout);
// Parses "paper", "extended", "extended-tank" or "extended-wind"; throws firefleet::Error otherwise.
FeatureLayout ParseFeatureLayout(const std::string& name);
// True for the ids above (for model files).
bool IsKnownFeatureLayout(std::uint32_t id);

// Floats in the feature vector of `layout` for an h x w camera.
int FeatureSize(FeatureLayout layout, int camera_h, int camera_w);

// Writes the features of `obs` into `out` (FeatureSize(layout, obs.image.h, obs.image.w)
// floats; throws firefleet::Error on a size mismatch).
void WriteFeatures(FeatureLayout layout, const core::Observation& obs, std::span<float> out);

}  // namespace firefleet::learning
