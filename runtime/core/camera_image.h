// An agent's camera (SPEC §2): the h x w image of the cells around it, taken of the forest.
#pragma once

#include <array>

#include "runtime/core/forest.h"
#include "runtime/core/geometry.h"

namespace firefleet::core {

// Largest supported camera (odd sides up to 9).
inline constexpr int kMaxCameraSide = 9;

// An h x w camera image, row-major with the top row at the highest y; the agent is at the centre.
struct Image {
  int h = 3;
  int w = 3;
  std::array<Tree, kMaxCameraSide * kMaxCameraSide> pixels{};

  Tree At(int r, int c) const { return pixels[r * w + c]; }
  // Pixel at offset (dx, dy) from the agent in the agent frame; outside the image reads Healthy.
  Tree AtOffset(int dx, int dy) const {
    const int r = h / 2 - dy;
    const int c = w / 2 + dx;
    if (r < 0 || r >= h || c < 0 || c >= w) return Tree::kHealthy;
    return At(r, c);
  }
  Tree Centre() const { return AtOffset(0, 0); }
};

// The camera image an agent at `p` (agent frame) takes of `forest`; off-forest cells read Healthy.
Image TakeImage(const Forest& forest, Vec2i p, int h, int w);
// The same into `out` (sets h, w and the first h * w pixels; the others are left alone).
void TakeImageInto(const Forest& forest, Vec2i p, int h, int w, Image& out);

}  // namespace firefleet::core
