// A fixed-capacity ring buffer of transitions (s, a, R, s', discount) for DQN.
//
// `discount` is the factor applied to the bootstrap value of s': gamma^n for an n-step
// transition that did not end, 0 when the episode ended within the n steps. Storage is
// allocated once in the constructor (capacity columns; pages are touched only as they fill).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "runtime/core/learning/mlp.h"
#include "runtime/core/rng.h"

namespace firefleet::learning {

class ReplayBuffer {
 public:
  // Room for `capacity` transitions of `feature_size`-float states.
  ReplayBuffer(std::int64_t capacity, int feature_size);

  std::int64_t capacity() const { return capacity_; }
  int feature_size() const { return feature_size_; }
  // Transitions stored (<= capacity).
  std::int64_t size() const { return size_; }
  // Transitions ever added; once more than capacity, the oldest are overwritten.
  std::int64_t added() const { return added_; }

  // Appends one transition, overwriting the oldest when full. s and next have feature_size
  // floats; action in [0, 9).
  void Add(std::span<const float> s, int action, float reward, std::span<const float> next,
           float discount);

  // Draws `batch` transitions uniformly with replacement from the stored ones (size() > 0) and
  // writes them column by column: states and next_states are feature_size x batch (the caller
  // allocates them), actions/rewards/discounts have batch entries. Does not allocate.
  void Sample(core::Rng& rng, int batch, Eigen::Ref<MatrixXf> states, Eigen::Ref<MatrixXf> next_states,
              std::span<int> actions, std::span<float> rewards, std::span<float> discounts) const;

  // Slot i (0 <= i < size()) in storage order, for tests and checkpoints.
  auto state(std::int64_t i) const { return states_.col(i); }
  auto next_state(std::int64_t i) const { return next_.col(i); }
  int action(std::int64_t i) const { return actions_[i]; }
  float reward(std::int64_t i) const { return rewards_[i]; }
  float discount(std::int64_t i) const { return discounts_[i]; }
  // Index of the slot the next Add() writes.
  std::int64_t head() const { return head_; }

  // Checkpoint restore: after the slots were written through mutable_state(),
  // mutable_next_state() and SetScalars(), sets the counters.
  void RestoreCounters(std::int64_t size, std::int64_t head, std::int64_t added);
  // Raw column access for checkpoint restore (slot i, 0 <= i < capacity).
  float* mutable_state(std::int64_t i) { return states_.col(i).data(); }
  float* mutable_next_state(std::int64_t i) { return next_.col(i).data(); }
  // Action, reward and discount of slot i (0 <= i < capacity).
  void SetScalars(std::int64_t i, int action, float reward, float discount);

 private:
  std::int64_t capacity_;
  int feature_size_;
  MatrixXf states_;
  MatrixXf next_;
  std::vector<std::uint8_t> actions_;
  std::vector<float> rewards_;
  std::vector<float> discounts_;
  std::int64_t size_ = 0;
  std::int64_t head_ = 0;
  std::int64_t added_ = 0;
};

}  // namespace firefleet::learning
