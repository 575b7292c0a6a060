// Where agents may go (the world option --bounds) and how a move is kept there.
#pragma once

#include <cstdint>
#include <string>

#include "runtime/core/geometry.h"

namespace firefleet::core {

// Observation::allowed with every move allowed.
inline constexpr std::uint16_t kAllMovesMask = (1u << kNumMoves) - 1;

// Where agents may go (world option --bounds; docs/design.md), in the agent frame of SPEC §2:
//   kNone   anywhere (SPEC §2: agents may leave the forest);
//   kRim    x in [0, W + 1], y in [0, H + 1]: the forest and its one-cell rim (the frame the
//           Robotarium lattice shows);
//   kForest x in [1, W], y in [1, H]: the forest cells.
enum class Bounds { kNone, kRim, kForest };
const char* BoundsName(Bounds bounds);
// Parses "none", "rim" or "forest"; throws firefleet::Error otherwise.
Bounds ParseBounds(const std::string& name);
// The allowed frame of `bounds` for a height x width forest (unbounded for kNone).
Frame AllowedFrame(Bounds bounds, int height, int width);
// Bit m set when p + Delta(m) lies in `frame` (kAllMovesMask when unbounded).
std::uint16_t AllowedMoves(const Frame& frame, Vec2i p);
// The move an agent at `p` makes instead of `m` to stay in `frame`: the target t = p + m is
// clamped into the frame (t'), and the move is t' - p with each component clamped to [-1, 1].
// `m` itself when its target is inside; from outside the frame, one step towards it.
Move BoundedMove(const Frame& frame, Vec2i p, Move m);

}  // namespace firefleet::core
