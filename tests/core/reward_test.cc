// The training reward of SPEC §3, branch by branch.
#include <gtest/gtest.h>

#include "runtime/core/reward.h"
#include "runtime/core/world.h"
#include "tests/core/test_util.h"

namespace firefleet::core {
namespace {

using testing::ForestFromRows;

// A 7 x 7 forest; the agent stands at the centre cell (row 3, col 3) = agent frame (4, 4).
// q_fire is placed to the agent's left, (1, 4), so r = (1, 0): the clockwise direction is down
// and "clockwise" moves are those with -cross(r, m) >= 0, i.e. m.y <= 0.
Observation ObsIn(const Forest& f) {
  Observation obs;
  obs.id = 0;
  obs.p = {4, 4};
  obs.q_fire = {1.0, 4.0};
  obs.image = TakeImage(f, obs.p, 3, 3);
  obs.memory = true;
  return obs;
}

TEST(Reward, BurningBoundaryTreeIsPlusOne) {
  // Target down (row 4, col 3) burns and has a healthy 4-neighbour. Down is clockwise: +1.
  const Forest f = ForestFromRows(
      {".......", ".......", ".......", ".......", "...F...", ".......", "......."});
  EXPECT_DOUBLE_EQ(Reward(ObsIn(f), Move::kDown, f), 1.0 + 1.0);
}

TEST(Reward, BurningInteriorTreeIsMinusTwo) {
  const Forest f = ForestFromRows(
      {".......", ".......", ".......", "...B...", "..BFB..", "...B...", "......."});
  EXPECT_DOUBLE_EQ(Reward(ObsIn(f), Move::kDown, f), -2.0 + 1.0);
}

TEST(Reward, BurningTreeAtTheEdgeCountsOutsideAsHealthy) {
  // 3 x 3 forest, all burnt except the burning top-middle cell; agent at centre (2, 2) moves up.
  const Forest f = ForestFromRows({"BFB", "BBB", "BBB"});
  Observation obs;
  obs.p = {2, 2};
  obs.q_fire = {0.0, 2.0};  // to the left: r = (1, 0); up is not clockwise
  obs.image = TakeImage(f, obs.p, 3, 3);
  EXPECT_DOUBLE_EQ(Reward(obs, Move::kUp, f), 1.0);
}

TEST(Reward, HealthyTreeNearFireIsPlusHalf) {
  // Target down-right (row 4, col 4) healthy with a burnt diagonal neighbour (row 5, col 5).
  const Forest f = ForestFromRows(
      {".......", ".......", ".......", ".......", ".......", ".....B.", "......."});
  EXPECT_DOUBLE_EQ(Reward(ObsIn(f), Move::kDownRight, f), 0.5 + 1.0);
}

TEST(Reward, HealthyTreeFarFromFireIsMinusOne) {
  const Forest f = ForestFromRows(
      {".......", ".......", ".......", ".......", ".......", ".......", "......F"});
  // Up is not clockwise (m.y > 0): only the -1.
  EXPECT_DOUBLE_EQ(Reward(ObsIn(f), Move::kUp, f), -1.0);
}

TEST(Reward, OffForestTargetReadsHealthy) {
  const Forest f = ForestFromRows({"...", "...", "..."});
  Observation obs;
  obs.p = {1, 3};  // top-left cell; moving up-left leaves the forest
  obs.q_fire = {10.0, 10.0};
  obs.image = TakeImage(f, obs.p, 3, 3);
  // r = unit(-9, -7); up-left m = (-1, 1)/sqrt2: -cross = -(r.x*m.y - r.y*m.x) = -(-9-7)/.. > 0.
  EXPECT_DOUBLE_EQ(Reward(obs, Move::kUpLeft, f), -1.0 + 1.0);
}

TEST(Reward, BurntTargetGivesNothing) {
  const Forest f = ForestFromRows(
      {".......", ".......", ".......", ".......", "...B...", ".......", "......."});
  EXPECT_DOUBLE_EQ(Reward(ObsIn(f), Move::kDown, f), 1.0);  // only the clockwise bonus
}

TEST(Reward, CollisionPenaltyWhenYieldingAgentEndsNextToNearest) {
  const Forest f = ForestFromRows(
      {".......", ".......", ".......", ".......", "...B...", ".......", "......."});
  Observation obs = ObsIn(f);
  obs.id = 2;
  obs.nearest = Beacon{1, {5, 3}};  // next to the target (4, 3)
  EXPECT_DOUBLE_EQ(Reward(obs, Move::kDown, f), -10.0 + 1.0);
  obs.id = 0;  // does not yield: no penalty
  obs.nearest = Beacon{1, {5, 3}};
  EXPECT_DOUBLE_EQ(Reward(obs, Move::kDown, f), 1.0);
}

TEST(Reward, EscapeBonusWhenYieldingAgentLeavesTheSafetyRadius) {
  const Forest f = ForestFromRows(
      {".......", ".......", ".......", ".......", "...B...", ".......", "......."});
  Observation obs = ObsIn(f);
  obs.id = 2;
  obs.nearest = Beacon{1, {4, 5}};  // distance 1 from p = (4, 4); target (4, 3) is 2 away
  EXPECT_DOUBLE_EQ(Reward(obs, Move::kDown, f), 1.0 + 1.0);
}

TEST(Reward, StayCountsAsClockwise) {
  const Forest f = ForestFromRows(
      {".......", ".......", ".......", "...B...", ".......", ".......", "......."});
  // Staying on the burnt own cell: 0 for the target, +1 clockwise.
  EXPECT_DOUBLE_EQ(Reward(ObsIn(f), Move::kStay, f), 1.0);
}

}  // namespace
}  // namespace firefleet::core
