// The DQN update machinery, independent of the forest: online and target Q-networks, Adam, the
// replay buffer and preallocated minibatch buffers. The forest trainer (dqn_trainer.h) and the
// toy-MDP tests drive the same Update().
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "runtime/core/learning/adam.h"
#include "runtime/core/learning/mlp.h"
#include "runtime/core/learning/replay_buffer.h"
#include "runtime/core/rng.h"

namespace firefleet::learning {

struct LearnerOptions {
  std::vector<int> sizes;                 // {features, hidden..., actions}
  std::int64_t replay_capacity = 1'000'000;
  int batch = 32;
  AdamOptions adam;
  int target_sync = 6000;                 // updates between target copies
  bool huber = false;
  bool double_dqn = false;
};

class DqnLearner {
 public:
  // Initialises the online network from `init_rng` (He-uniform) and copies it to the target.
  DqnLearner(const LearnerOptions& options, core::Rng& init_rng);

  const LearnerOptions& options() const { return options_; }
  Mlp& online() { return online_; }
  const Mlp& online() const { return online_; }
  Mlp& target() { return target_; }
  Adam& adam() { return adam_; }
  ReplayBuffer& replay() { return replay_; }
  const ReplayBuffer& replay() const { return replay_; }
  std::int64_t updates() const { return updates_; }
  void set_updates(std::int64_t updates) { updates_ = updates; }

  // One gradient step on a minibatch drawn uniformly from the replay buffer (which must hold at
  // least one transition); returns the minibatch's mean TD loss. Every target_sync updates the
  // target network becomes a copy of the online one. Does not allocate.
  double Update(core::Rng& rng);

  // Copies the online parameters into the target network.
  void SyncTarget();

 private:
  LearnerOptions options_;
  Mlp online_;
  Mlp target_;
  Adam adam_;
  ReplayBuffer replay_;
  MlpWorkspace ws_online_;   // Q(s, .) and back-propagation
  MlpWorkspace ws_next_;     // online Q(s', .) for Double DQN
  MlpWorkspace ws_target_;   // target Q(s', .)
  VectorXf grad_;  // aligned like the parameters, so results do not depend on heap layout
  std::vector<int> actions_;
  std::vector<float> rewards_;
  std::vector<float> discounts_;
  std::vector<float> targets_;
  std::int64_t updates_ = 0;
};

// TD loss helper, exposed for tests: fills dloss (9 x batch, zero except the taken actions) for
// predictions q (9 x batch) against targets y and returns the mean loss over the batch.
// Squared: mean (q_a - y)^2; Huber: mean of 0.5 d^2 (|d| <= 1) or |d| - 0.5.
double TdLoss(const Eigen::Ref<const MatrixXf>& q, std::span<const int> actions, std::span<const float> targets,
              bool huber, Eigen::Ref<MatrixXf> dloss);

}  // namespace firefleet::learning
