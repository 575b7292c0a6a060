#include "runtime/core/bounds.h"

#include <algorithm>

#include "runtime/core/enum_names.h"

namespace firefleet::core {

namespace {
constexpr EnumName<Bounds> kBoundsNames[] = {
    {Bounds::kNone, "none"}, {Bounds::kRim, "rim"}, {Bounds::kForest, "forest"}};
}  // namespace

const char* BoundsName(Bounds bounds) { return NameOf<Bounds>(kBoundsNames, bounds); }

Bounds ParseBounds(const std::string& name) {
  return ParseName<Bounds>(kBoundsNames, name, "--bounds");
}

Frame AllowedFrame(Bounds bounds, int height, int width) {
  switch (bounds) {
    case Bounds::kNone: break;
    case Bounds::kRim: return {true, {0, 0}, {width + 1, height + 1}};
    case Bounds::kForest: return {true, {1, 1}, {width, height}};
  }
  return {};
}

std::uint16_t AllowedMoves(const Frame& frame, Vec2i p) {
  if (!frame.bounded) return kAllMovesMask;
  std::uint16_t allowed = 0;
  for (int m = 0; m < kNumMoves; ++m) {
    if (frame.Contains(p + Delta(static_cast<Move>(m)))) allowed |= 1u << m;
  }
  return allowed;
}

Move BoundedMove(const Frame& frame, Vec2i p, Move m) {
  const Vec2i t = p + Delta(m);
  if (frame.Contains(t)) return m;
  const Vec2i d = frame.Clamp(t) - p;
  return MoveFromDelta(std::clamp(d.x, -1, 1), std::clamp(d.y, -1, 1));
}

}  // namespace firefleet::core
