// The MADQN policy: every agent with c = true takes the greedy move of the shared Q-network.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <utility>

#include "runtime/core/learning/model_file.h"
#include "runtime/core/policy.h"

namespace firefleet::learning {

class MadqnPolicy final : public core::Policy {
 public:
  // `model` is shared read-only between copies (one per thread); each copy owns its scratch.
  explicit MadqnPolicy(std::shared_ptr<const QModel> model);

  std::string name() const override { return "madqn"; }

  // All observations of a step are packed into one feature matrix (features x n) and answered
  // by one batched forward pass; each agent then takes its argmax move over the moves its frame
  // allows (ties to the lower index; the model's ActionRule may exclude moves first;
  // ChooseAllowedMove). Throws firefleet::Error when an image is not the model's camera size.
  // Allocates only when n exceeds every earlier batch.
  void Act(std::span<const core::Observation> obs, std::span<core::Move> out) override;

  // Q-values of the last Act() call, 9 x n (column i belongs to obs[i]).
  auto last_q_values() const { return std::as_const(workspace_).output(last_batch_); }

  const QModel& model() const { return *model_; }
  // Only the rules that exclude remembered trees read the interval memory.
  bool needs_interval_memory() const override;

 private:
  std::shared_ptr<const QModel> model_;
  MlpWorkspace workspace_;
  int last_batch_ = 0;
};

// True for the rules that read the interval memory (Observation::treated): beacon-economy and
// fire-first.
bool ReadsIntervalMemory(ActionRule rule);

// The index of the largest of `q` (9 values), ties to the lower index.
int ArgMax(const float* q, int n);

// ActionRule::kTankEconomy: bit m set when move m is allowed. While the agent's own tank is
// finite (obs.capacity > 0, obs.tank >= 0) a move whose target is burning (per the image) is
// not allowed if it is the stay move (the agent treated its own tree when it arrived), if its
// target is the nearest agent's position (that agent treated it), or if this agent must yield
// (e = 1) and the target is within one cell (Chebyshev) of the nearest agent (the two would
// likely dump on the same tree). With an unlimited tank every move is allowed. Uses the
// agent's own camera, tank and nearest beacon only; a dump on a tree already treated in the
// same model-update interval is wasted (SPEC §2), which is what the rule avoids.
std::uint32_t TankEconomyAllows(const core::Observation& obs);
// ActionRule::kBeaconEconomy: bit m set when move m is allowed. A move onto a burning tree (per
// the image) is not allowed if its target cell is marked in the agent's interval memory
// (obs.treated, AgentBrain::Sense(obs, heard): this agent or an agent it heard stood on it after
// a step of the current model-update interval, so it holds retardant until the next update),
// whatever the tank; while the tank is finite, also not if this agent must yield (e = 1) and
// the target is within one cell (Chebyshev) of the nearest agent. Uses the agent's own camera,
// tank, clock and the beacons it heard only.
std::uint32_t BeaconEconomyAllows(const core::Observation& obs);
// ActionRule::kFireFirst: bit m set when move m is allowed: BeaconEconomyAllows with the yield
// part whatever the tank (a move onto a burning tree within one cell, Chebyshev, of the
// nearest agent is not allowed when this agent must yield, e = 1).
std::uint32_t FireFirstAllows(const core::Observation& obs);
// The move `rule` takes for `obs` given its Q-values `q` (9 values; ties to the lower index).
// argmax: the argmax. tank-economy: the argmax over TankEconomyAllows. beacon-economy: the
// argmax if BeaconEconomyAllows allows it, else the best allowed move onto a burning tree, else
// the best allowed move. fire-first: the best-Q move onto a burning tree that
// FireFirstAllows allows if there is one, else beacon-economy's steps over FireFirstAllows. When every move is
// excluded, the argmax.
int ChooseMove(ActionRule rule, const core::Observation& obs, const float* q);
// ChooseMove over the moves the frame allows (obs.allowed, --bounds): the Q-values of the moves
// whose target lies outside are -infinity before `rule` chooses, so it takes its best allowed
// move. With every move allowed this is ChooseMove; with none (an agent outside the frame) it
// is ChooseMove on the plain Q-values, and AgentBrain::Commit keeps the move in the frame.
int ChooseAllowedMove(ActionRule rule, const core::Observation& obs, const float* q);

}  // namespace firefleet::learning
