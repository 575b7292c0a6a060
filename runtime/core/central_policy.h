// "central": a full-information reference policy (docs/design.md "The central reference
// policy"). It reads the true forest and the true spread model and assigns the agents to
// fire-front cells greedily, by the expected number of ignitions a retardant drop there can
// prevent, discounted by the steps needed to get there. The agents keep their own motion limits,
// u_limit, capacity and refill rules: the policy only picks each agent's move, and AgentBrain
// turns it into the step's decision as for every other policy. In-process only.
//
// It is a baseline, not an optimum: the assignment is greedy and one step deep.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "runtime/core/policy.h"

namespace firefleet::core {

struct CentralOptions {
  // Score of sending an agent to a target d steps away: value * discount^d.
  double discount = 0.6;
  // Weight of a threatened tree's own healthy neighbours in a target's value (0 = count only
  // the next update's ignitions).
  double onward = 1.0;
  // Candidate targets kept per agent for the global assignment (its best-scored ones).
  int targets_per_agent = 12;
};

class CentralPolicy final : public Policy {
 public:
  explicit CentralPolicy(CentralOptions options = {});

  std::string name() const override { return "central"; }
  bool needs_interval_memory() const override { return false; }
  bool reads_world() const override { return true; }
  void SeeWorld(const World& world) override { world_ = &world; }
  // obs: every agent of the world (memory c true or not), as RunEpisode hands them. Throws
  // firefleet::Error when SeeWorld was not called for this step (a runtime without the world).
  void Act(std::span<const Observation> obs, std::span<Move> out) override;

 private:
  struct Target {
    Vec2i p;             // agent frame
    int cell = 0;        // row-major lattice index
    double value = 0.0;  // expected ignitions of its healthy neighbours in one update
    bool treated = false;  // retardant already dumped on it in this interval
  };
  struct Pair {
    double score = 0.0;
    int agent = 0;
    int target = 0;
  };
  // Fills targets_ from the true forest: burning trees with at least one healthy 4-neighbour.
  void FindTargets(const World& world);
  // The move of agent `a` (at p, allowed moves `allowed`) towards targets_[t] (or stay when
  // t < 0), avoiding burning cells it would treat for nothing.
  Move MoveTowards(const World& world, Vec2i p, std::uint16_t allowed, int t, bool limited);

  CentralOptions options_;
  std::vector<double> discount_pow_;     // discount^steps, steps 0 .. kMaxSteps
  const World* world_ = nullptr;
  std::vector<Target> targets_;
  std::vector<int> target_at_;           // per lattice cell: its index in targets_, or -1
  std::vector<Pair> pairs_, best_;
  std::vector<int> assigned_;            // target index per agent, -1 = none
  std::vector<char> target_taken_;
  std::vector<Vec2i> claimed_;           // burning cells some agent lands on this step
};

}  // namespace firefleet::core
