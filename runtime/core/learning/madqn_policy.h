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
  // by one batched forward pass; each agent then takes its argmax move (ties to the lower
  // index). Throws firefleet::Error when an image is not the model's camera size. Allocates only
  // when n exceeds every earlier batch.
  void Act(std::span<const core::Observation> obs, std::span<core::Move> out) override;

  // Q-values of the last Act() call, 9 x n (column i belongs to obs[i]).
  auto last_q_values() const { return std::as_const(workspace_).output(last_batch_); }

  const QModel& model() const { return *model_; }

 private:
  std::shared_ptr<const QModel> model_;
  MlpWorkspace workspace_;
  int last_batch_ = 0;
};

// The index of the largest of `q` (9 values), ties to the lower index.
int ArgMax(const float* q, int n);

}  // namespace firefleet::learning
