#include "runtime/core/learning/replay_buffer.h"

#include "runtime/core/check.h"

namespace firefleet::learning {

ReplayBuffer::ReplayBuffer(std::int64_t capacity, int feature_size)
    : capacity_(capacity), feature_size_(feature_size) {
  FIREFLEET_THROW_UNLESS(capacity >= 1, "replay capacity must be >= 1, got ", capacity);
  FIREFLEET_THROW_UNLESS(feature_size >= 1, "replay feature size must be >= 1, got ", feature_size);
  states_.resize(feature_size, capacity);
  next_.resize(feature_size, capacity);
  actions_.resize(capacity);
  rewards_.resize(capacity);
  discounts_.resize(capacity);
}

void ReplayBuffer::Add(std::span<const float> s, int action, float reward,
                       std::span<const float> next, float discount) {
  FIREFLEET_THROW_UNLESS(static_cast<int>(s.size()) == feature_size_ &&
                             static_cast<int>(next.size()) == feature_size_,
                         "replay: states of ", s.size(), " and ", next.size(), " floats, expected ",
                         feature_size_);
  FIREFLEET_THROW_UNLESS(action >= 0 && action < 9, "replay: action ", action, " out of range");
  states_.col(head_) = Eigen::Map<const VectorXf>(s.data(), feature_size_);
  next_.col(head_) = Eigen::Map<const VectorXf>(next.data(), feature_size_);
  SetScalars(head_, action, reward, discount);
  head_ = (head_ + 1) % capacity_;
  if (size_ < capacity_) ++size_;
  ++added_;
}

void ReplayBuffer::SetScalars(std::int64_t i, int action, float reward, float discount) {
  actions_[i] = static_cast<std::uint8_t>(action);
  rewards_[i] = reward;
  discounts_[i] = discount;
}

void ReplayBuffer::Sample(core::Rng& rng, int batch, Eigen::Ref<MatrixXf> states,
                          Eigen::Ref<MatrixXf> next_states, std::span<int> actions,
                          std::span<float> rewards, std::span<float> discounts) const {
  FIREFLEET_THROW_UNLESS(size_ > 0, "replay: cannot sample from an empty buffer");
  for (int b = 0; b < batch; ++b) {
    const auto i = static_cast<std::int64_t>(rng.UniformInt(static_cast<std::uint64_t>(size_)));
    states.col(b) = states_.col(i);
    next_states.col(b) = next_.col(i);
    actions[b] = actions_[i];
    rewards[b] = rewards_[i];
    discounts[b] = discounts_[i];
  }
}

void ReplayBuffer::RestoreCounters(std::int64_t size, std::int64_t head, std::int64_t added) {
  FIREFLEET_THROW_UNLESS(size >= 0 && size <= capacity_ && head >= 0 && head < capacity_ &&
                             added >= size,
                         "replay checkpoint: bad counters size=", size, " head=", head,
                         " added=", added, " capacity=", capacity_);
  size_ = size;
  head_ = head;
  added_ = added;
}

}  // namespace firefleet::learning
