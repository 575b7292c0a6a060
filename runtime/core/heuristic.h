// The paper's rules for moving without a network (SPEC §3): the approach rule before the agent
// has seen fire, and the hand-tuned heuristic after.
#pragma once

#include <array>
#include <cstdint>

#include "runtime/core/geometry.h"
#include "runtime/core/observation.h"

namespace firefleet::core {

// Approach rule (c = false): the non-stay move whose target is nearest q_fire in L1 distance,
// ties broken up, right, down, left, up-left, up-right, down-right, down-left.
Move ApproachMove(Vec2i p, Vec2d q_fire);

// The paper's hand-tuned heuristic for c = true (SPEC §3 steps 1-5).
Move HeuristicMove(const Observation& obs);
// The same, given step 2's proposal ClockwiseProposal(obs.p, obs.q_fire).
Move HeuristicMove(const Observation& obs, Move proposal);

// ClockwiseProposal memoised by position for the current fire alert (a team plays over the same
// few hundred cells, and the alert changes only with the episode's fire): the same answers.
class ProposalCache {
 public:
  Move Get(Vec2i p, Vec2d q_fire);

 private:
  static constexpr int kSide = 64;  // direct-mapped by (x mod 64, y mod 64)
  struct Entry {
    Vec2i p;
    std::uint32_t generation = 0;  // valid when equal to the cache's generation
    Move move = Move::kStay;
  };
  std::array<Entry, kSide * kSide> entries_{};
  Vec2d q_fire_;
  bool has_q_ = false;
  std::uint32_t generation_ = 0;
};

// The heuristic's parts, exposed for tests.
Move ClockwiseProposal(Vec2i p, Vec2d q_fire);
std::array<Move, 2> LeftMoves(Move proposal);
Move RightMove(Move proposal);

}  // namespace firefleet::core
