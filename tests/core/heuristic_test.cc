// The paper's heuristic, SPEC §3 steps 1-5, with situations worked out by hand.
// Fire centre q = (25.5, 25.5) unless stated; moves are in the agent frame (y up).
#include <gtest/gtest.h>

#include "runtime/core/heuristic.h"
#include "tests/core/test_util.h"

namespace firefleet::core {
namespace {

using testing::ImageFromRows;

constexpr Vec2d kQ{25.5, 25.5};

Observation At(Vec2i p, const std::vector<std::string>& image) {
  Observation obs;
  obs.id = 0;
  obs.p = p;
  obs.q_fire = kQ;
  obs.image = ImageFromRows(image);
  obs.memory = true;
  return obs;
}

TEST(Heuristic, ProposalIsTheMostClockwiseMove) {
  // Directly above the fire (r = (0, 1)): clockwise is to the right.
  EXPECT_EQ(ClockwiseProposal({25, 40}, {25.0, 25.0}), Move::kRight);
  // Right of the fire: clockwise is down.
  EXPECT_EQ(ClockwiseProposal({40, 25}, {25.0, 25.0}), Move::kDown);
  // Below: left. Left of the fire: up.
  EXPECT_EQ(ClockwiseProposal({25, 10}, {25.0, 25.0}), Move::kLeft);
  EXPECT_EQ(ClockwiseProposal({10, 25}, {25.0, 25.0}), Move::kUp);
  // Up-right of the fire (r along the diagonal): down-right.
  EXPECT_EQ(ClockwiseProposal({35, 35}, {25.0, 25.0}), Move::kDownRight);
  EXPECT_EQ(ClockwiseProposal({15, 15}, {25.0, 25.0}), Move::kUpLeft);
}

TEST(Heuristic, ProposalTieGoesToUpLeftWhenAgentIsAtTheFireCentre) {
  // r = 0: every move has cross product 0; the first in the order up-left, up, ... wins.
  EXPECT_EQ(ClockwiseProposal({25, 25}, {25.0, 25.0}), Move::kUpLeft);
}

TEST(Heuristic, LeftAndRightMovesFollowTheTable) {
  struct Row {
    Move proposal, left1, left2, right;
  };
  const Row table[] = {
      {Move::kUpLeft, Move::kDownLeft, Move::kLeft, Move::kUp},
      {Move::kUp, Move::kLeft, Move::kUpLeft, Move::kUpRight},
      {Move::kUpRight, Move::kUpLeft, Move::kUp, Move::kRight},
      {Move::kRight, Move::kUp, Move::kUpRight, Move::kDownRight},
      {Move::kDownRight, Move::kUpRight, Move::kRight, Move::kDown},
      {Move::kDown, Move::kRight, Move::kDownRight, Move::kDownLeft},
      {Move::kDownLeft, Move::kDownRight, Move::kDown, Move::kLeft},
      {Move::kLeft, Move::kDown, Move::kDownLeft, Move::kUpLeft},
  };
  for (const Row& r : table) {
    const auto left = LeftMoves(r.proposal);
    EXPECT_EQ(left[0], r.left1) << MoveName(r.proposal);
    EXPECT_EQ(left[1], r.left2) << MoveName(r.proposal);
    EXPECT_EQ(RightMove(r.proposal), r.right) << MoveName(r.proposal);
  }
}

// Agent directly above the fire at (25, 40): proposal right; left moves up, up-right; right
// move down-right.
constexpr Vec2i kAbove{25, 40};

TEST(Heuristic, TakesFirstLeftMoveOntoBurningTree) {
  EXPECT_EQ(HeuristicMove(At(kAbove, {".FF", "...", "..."})), Move::kUp);
}

TEST(Heuristic, TakesSecondLeftMoveWhenOnlyItBurns) {
  EXPECT_EQ(HeuristicMove(At(kAbove, {"..F", "...", "..."})), Move::kUpRight);
}

TEST(Heuristic, BurningBeatsBurntOnTheLeft) {
  // Up is burnt, up-right burns: the burning one wins even though it is the second left move.
  EXPECT_EQ(HeuristicMove(At(kAbove, {".BF", "...", "..."})), Move::kUpRight);
}

TEST(Heuristic, TakesBurntLeftMoveWhenNothingBurnsThere) {
  EXPECT_EQ(HeuristicMove(At(kAbove, {"..B", "...", "..."})), Move::kUpRight);
  EXPECT_EQ(HeuristicMove(At(kAbove, {".BB", "...", "..."})), Move::kUp);
}

TEST(Heuristic, FireOutsideTheLeftMovesIsIgnored) {
  // Burning trees only down-left and left: not left moves of "right".
  const Observation obs = At(kAbove, {"...", "F.B", "F.."});
  // Proposal right targets a burnt tree: step 4 does not apply either.
  EXPECT_EQ(HeuristicMove(obs), Move::kRight);
}

TEST(Heuristic, TurnsRightIntoHealthyForestFarFromFire) {
  // Target (right) is healthy; its 8 neighbours in the image: up, up-right, centre, down,
  // down-right, plus 3 off-image (healthy) = 8 healthy >= 6.
  EXPECT_EQ(HeuristicMove(At(kAbove, {"...", "...", "..."})), Move::kDownRight);
}

TEST(Heuristic, KeepsProposalWhenTargetHasFewerThanSixHealthyNeighbours) {
  // Neighbours of the right target inside the image: (0,1) up, (1,1) up-right, (0,0) centre,
  // (0,-1) down, (1,-1) down-right. Make three of them burnt -> 5 healthy.
  // Up and up-right must not be fire/burnt (or step 3 fires), so use centre, down, down-right.
  EXPECT_EQ(HeuristicMove(At(kAbove, {"...", ".B.", ".BB"})), Move::kRight);
  // Two non-healthy -> 6 healthy -> turn right.
  EXPECT_EQ(HeuristicMove(At(kAbove, {"...", ".B.", ".B."})), Move::kDownRight);
}

TEST(Heuristic, NoRightTurnWhenProposedTargetIsNotHealthy) {
  EXPECT_EQ(HeuristicMove(At(kAbove, {"...", "..F", "..."})), Move::kRight);
}

TEST(Heuristic, YieldsToLowerIdWithinSafetyRadius) {
  Observation obs = At(kAbove, {"...", "...", "..."});  // would turn down-right to (26, 39)
  obs.id = 3;
  obs.nearest = Beacon{1, {27, 39}};  // distance 1 from the target
  EXPECT_EQ(HeuristicMove(obs), Move::kStay);
  obs.nearest = Beacon{1, {28, 39}};  // distance 2: no need to stop
  EXPECT_EQ(HeuristicMove(obs), Move::kDownRight);
}

TEST(Heuristic, DoesNotYieldToHigherId) {
  Observation obs = At(kAbove, {"...", "...", "..."});
  obs.id = 1;
  obs.nearest = Beacon{3, {26, 39}};  // standing on the target
  EXPECT_EQ(HeuristicMove(obs), Move::kDownRight);
}

TEST(Heuristic, YieldUsesTheChosenMoveNotTheProposal) {
  // Step 3 picks up (25, 41); the nearest agent sits at (25, 42), distance 1 -> stay.
  Observation obs = At(kAbove, {".F.", "...", "..."});
  obs.id = 5;
  obs.nearest = Beacon{0, {25, 42}};
  EXPECT_EQ(HeuristicMove(obs), Move::kStay);
  // Nearest agent at (27, 40) instead: distance from up's
  // target (25, 41) is sqrt(5) > 1 -> no stop.
  obs.nearest = Beacon{0, {27, 40}};
  EXPECT_EQ(HeuristicMove(obs), Move::kUp);
}

}  // namespace
}  // namespace firefleet::core
