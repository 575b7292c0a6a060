// Lattice geometry in the agent frame: x = col + 1, y = H - row (y points up).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string_view>

namespace firefleet::core {

struct Vec2i {
  int x = 0;
  int y = 0;
  friend constexpr Vec2i operator+(Vec2i a, Vec2i b) { return {a.x + b.x, a.y + b.y}; }
  friend constexpr Vec2i operator-(Vec2i a, Vec2i b) { return {a.x - b.x, a.y - b.y}; }
  friend constexpr bool operator==(Vec2i a, Vec2i b) = default;
};

struct Vec2d {
  double x = 0.0;
  double y = 0.0;
  friend constexpr bool operator==(Vec2d a, Vec2d b) = default;
};

// Squared Euclidean distance between lattice points (exact).
constexpr long long DistanceSquared(Vec2i a, Vec2i b) {
  const long long dx = a.x - b.x;
  const long long dy = a.y - b.y;
  return dx * dx + dy * dy;
}

// Unit vector of (x, y); the zero vector when both are zero.
inline Vec2d Unit(double x, double y) {
  const double n = std::sqrt(x * x + y * y);
  if (n == 0.0) return {0.0, 0.0};
  return {x / n, y / n};
}

// 2-D cross product a.x * b.y - a.y * b.x.
constexpr double Cross(Vec2d a, Vec2d b) { return a.x * b.y - a.y * b.x; }

// The nine agent moves. The index order is the Q-network's output order: row-major over the
// 3 x 3 neighbourhood with the top row (dy = +1) first, so index 4 is "stay".
enum class Move : std::uint8_t {
  kUpLeft = 0,
  kUp = 1,
  kUpRight = 2,
  kLeft = 3,
  kStay = 4,
  kRight = 5,
  kDownLeft = 6,
  kDown = 7,
  kDownRight = 8,
};
inline constexpr int kNumMoves = 9;

constexpr Vec2i Delta(Move m) {
  const int i = static_cast<int>(m);
  return {i % 3 - 1, 1 - i / 3};
}

// The move with offset (dx, dy), each in {-1, 0, 1}.
constexpr Move MoveFromDelta(int dx, int dy) {
  return static_cast<Move>((1 - dy) * 3 + (dx + 1));
}

constexpr int Index(Move m) { return static_cast<int>(m); }

// Unit vectors of the nine moves' directions (stay: zero), by move index.
inline constexpr double kInvSqrt2 = 0.70710678118654752440;
inline constexpr Vec2d kUnitMoves[kNumMoves] = {
    {-kInvSqrt2, kInvSqrt2}, {0.0, 1.0},  {kInvSqrt2, kInvSqrt2},
    {-1.0, 0.0},             {0.0, 0.0},  {1.0, 0.0},
    {-kInvSqrt2, -kInvSqrt2}, {0.0, -1.0}, {kInvSqrt2, -kInvSqrt2}};
constexpr Vec2d UnitMove(Move m) { return kUnitMoves[Index(m)]; }

// A rectangle of lattice points in the agent frame, edges included (lo <= hi), or the whole
// plane when `bounded` is false (the default).
struct Frame {
  bool bounded = false;
  Vec2i lo;
  Vec2i hi;

  constexpr bool Contains(Vec2i p) const {
    return !bounded || (p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y);
  }
  // The point of the frame nearest `p` (each coordinate clamped); `p` when unbounded.
  constexpr Vec2i Clamp(Vec2i p) const {
    if (!bounded) return p;
    return {p.x < lo.x ? lo.x : (p.x > hi.x ? hi.x : p.x),
            p.y < lo.y ? lo.y : (p.y > hi.y ? hi.y : p.y)};
  }
};

// "up-left", "up", ..., "stay", ..., "down-right" (logs, JSON and pictures).
std::string_view MoveName(Move m);

}  // namespace firefleet::core
