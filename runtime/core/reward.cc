#include "runtime/core/reward.h"

namespace firefleet::core {

double Reward(const Observation& obs, Move move, const Forest& forest) {
  const Vec2i d = Delta(move);
  const Vec2i target = obs.p + d;
  const Tree target_state = obs.image.AtOffset(d.x, d.y);
  const Cell cell = AgentFrameToCell(forest.height(), target);
  double reward = 0.0;

  if (target_state == Tree::kOnFire) {
    const bool boundary = forest.At(cell.row - 1, cell.col) == Tree::kHealthy ||
                          forest.At(cell.row + 1, cell.col) == Tree::kHealthy ||
                          forest.At(cell.row, cell.col - 1) == Tree::kHealthy ||
                          forest.At(cell.row, cell.col + 1) == Tree::kHealthy;
    reward += boundary ? 1.0 : -2.0;
  } else if (target_state == Tree::kHealthy) {
    bool near_fire = false;
    for (int a = -1; a <= 1 && !near_fire; ++a) {
      for (int b = -1; b <= 1; ++b) {
        if (a == 0 && b == 0) continue;
        const int r = cell.row + a;
        const int c = cell.col + b;
        if (forest.Inside(r, c) && forest.At(r, c) != Tree::kHealthy) {
          near_fire = true;
          break;
        }
      }
    }
    reward += near_fire ? 0.5 : -1.0;
  }

  if (MustYield(obs)) {
    const Vec2i pj = obs.nearest->p;
    if (DistanceSquared(target, pj) <= 1) {
      reward -= 10.0;
    } else if (DistanceSquared(obs.p, pj) <= 1) {
      reward += 1.0;
    }
  }

  const Vec2d r = Unit(obs.p.x - obs.q_fire.x, obs.p.y - obs.q_fire.y);
  if (-Cross(r, UnitMove(move)) >= 0.0) reward += 1.0;
  return reward;
}

}  // namespace firefleet::core
