// Policies decide the moves of agents whose memory c is true (the approach rule handles the
// others). A decentralised policy sees only observations, never the world; a full-information
// reference policy (central_policy.h) is also handed the true world before each step.
#pragma once

#include <functional>
#include <memory>
#include <span>
#include <string>

#include "runtime/core/heuristic.h"
#include "runtime/core/observation.h"

namespace firefleet::core {

class World;

class Policy {
 public:
  virtual ~Policy() = default;
  virtual std::string name() const = 0;
  // One move per observation; every obs has memory == true. out.size() == obs.size().
  // Batched so that a network can answer all agents of a step with one matrix product.
  virtual void Act(std::span<const Observation> obs, std::span<Move> out) = 0;
  // True when Act reads Observation::treated, the interval memory of heard beacons
  // (AgentBrain::Sense(obs, heard)); without it the caller may skip that memory, which costs
  // O(agents) per agent and step.
  virtual bool needs_interval_memory() const { return true; }

  // Full-information policies only. True when Act reads the true world: the in-process episode
  // (RunEpisode, so sim, eval and table2) then calls SeeWorld before every Act, and hands Act
  // every agent's observation, memory c true or not (the policy replaces the approach rule).
  // Runtimes that cannot show the world (the agent processes, tracked robots) never call
  // SeeWorld, and such a policy's Act throws there.
  virtual bool reads_world() const { return false; }
  // The world as it is before this step's moves; valid until Act returns.
  virtual void SeeWorld(const World& world) { (void)world; }
};

// The paper's hand-tuned heuristic (SPEC §3).
class HeuristicPolicy final : public Policy {
 public:
  std::string name() const override { return "heuristic"; }
  bool needs_interval_memory() const override { return false; }
  void Act(std::span<const Observation> obs, std::span<Move> out) override {
    for (size_t i = 0; i < obs.size(); ++i) {
      out[i] = HeuristicMove(obs[i], proposals_.Get(obs[i].p, obs[i].q_fire));
    }
  }

 private:
  ProposalCache proposals_;
};

// Makes one policy per worker thread (policies keep scratch buffers and are not shared).
using PolicyFactory = std::function<std::unique_ptr<Policy>()>;

}  // namespace firefleet::core
