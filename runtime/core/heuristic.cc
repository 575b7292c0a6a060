#include "runtime/core/heuristic.h"

#include <cmath>

namespace firefleet::core {

namespace {

// Values closer than this are ties (cross products and distances are computed in double).
constexpr double kTieEps = 1e-12;

}  // namespace

Move ApproachMove(Vec2i p, Vec2d q_fire) {
  static constexpr Move kOrder[8] = {Move::kUp,       Move::kRight,   Move::kDown,
                                     Move::kLeft,     Move::kUpLeft,  Move::kUpRight,
                                     Move::kDownRight, Move::kDownLeft};
  Move best = kOrder[0];
  double best_d = 0.0;
  for (int k = 0; k < 8; ++k) {
    const Vec2i d = Delta(kOrder[k]);
    const double dist = std::abs(p.x + d.x - q_fire.x) + std::abs(p.y + d.y - q_fire.y);
    if (k == 0 || dist < best_d - kTieEps) {
      best = kOrder[k];
      best_d = dist;
    }
  }
  return best;
}

Move ClockwiseProposal(Vec2i p, Vec2d q_fire) {
  static constexpr Move kOrder[8] = {Move::kUpLeft,   Move::kUp,   Move::kUpRight,
                                     Move::kLeft,     Move::kRight, Move::kDownLeft,
                                     Move::kDown,     Move::kDownRight};
  const Vec2d r = Unit(p.x - q_fire.x, p.y - q_fire.y);
  Move best = kOrder[0];
  double best_v = 0.0;
  for (int k = 0; k < 8; ++k) {
    const double v = Cross(r, UnitMove(kOrder[k]));
    if (k == 0 || v < best_v - kTieEps) {
      best = kOrder[k];
      best_v = v;
    }
  }
  return best;
}

std::array<Move, 2> LeftMoves(Move proposal) {
  switch (proposal) {
    case Move::kUpLeft: return {Move::kDownLeft, Move::kLeft};
    case Move::kUp: return {Move::kLeft, Move::kUpLeft};
    case Move::kUpRight: return {Move::kUpLeft, Move::kUp};
    case Move::kRight: return {Move::kUp, Move::kUpRight};
    case Move::kDownRight: return {Move::kUpRight, Move::kRight};
    case Move::kDown: return {Move::kRight, Move::kDownRight};
    case Move::kDownLeft: return {Move::kDownRight, Move::kDown};
    case Move::kLeft: return {Move::kDown, Move::kDownLeft};
    case Move::kStay: break;
  }
  return {Move::kStay, Move::kStay};
}

Move RightMove(Move proposal) {
  switch (proposal) {
    case Move::kUpLeft: return Move::kUp;
    case Move::kUp: return Move::kUpRight;
    case Move::kUpRight: return Move::kRight;
    case Move::kRight: return Move::kDownRight;
    case Move::kDownRight: return Move::kDown;
    case Move::kDown: return Move::kDownLeft;
    case Move::kDownLeft: return Move::kLeft;
    case Move::kLeft: return Move::kUpLeft;
    case Move::kStay: break;
  }
  return Move::kStay;
}

Move HeuristicMove(const Observation& obs) {
  return HeuristicMove(obs, ClockwiseProposal(obs.p, obs.q_fire));
}

Move ProposalCache::Get(Vec2i p, Vec2d q_fire) {
  if (!has_q_ || !(q_fire == q_fire_)) {
    has_q_ = true;
    q_fire_ = q_fire;
    if (++generation_ == 0) {  // the stamps wrapped: forget them for real
      entries_.fill(Entry{});
      generation_ = 1;
    }
  }
  Entry& e = entries_[static_cast<std::size_t>((p.x & (kSide - 1)) * kSide + (p.y & (kSide - 1)))];
  if (e.generation != generation_ || !(e.p == p)) e = {p, generation_, ClockwiseProposal(p, q_fire)};
  return e.move;
}

Move HeuristicMove(const Observation& obs, Move proposal) {
  const Image& img = obs.image;
  Move chosen = proposal;

  // Step 3: a burning tree to the left, else a burnt one.
  const std::array<Move, 2> left = LeftMoves(proposal);
  auto state_of = [&img](Move m) {
    const Vec2i d = Delta(m);
    return img.AtOffset(d.x, d.y);
  };
  bool turned_left = false;
  for (const Tree wanted : {Tree::kOnFire, Tree::kBurnt}) {
    for (const Move m : left) {
      if (state_of(m) == wanted) {
        chosen = m;
        turned_left = true;
        break;
      }
    }
    if (turned_left) break;
  }

  // Step 4: heading into healthy forest far from the fire line: turn right.
  if (!turned_left && state_of(proposal) == Tree::kHealthy) {
    const Vec2i d = Delta(proposal);
    int healthy = 0;
    for (int a = -1; a <= 1; ++a) {
      for (int b = -1; b <= 1; ++b) {
        if (a == 0 && b == 0) continue;
        healthy += img.AtOffset(d.x + a, d.y + b) == Tree::kHealthy;
      }
    }
    if (healthy >= 6) chosen = RightMove(proposal);
  }

  // Step 5: yield to the nearest agent.
  if (MustYield(obs) && DistanceSquared(obs.p + Delta(chosen), obs.nearest->p) <= 1) {
    chosen = Move::kStay;
  }
  return chosen;
}

}  // namespace firefleet::core
