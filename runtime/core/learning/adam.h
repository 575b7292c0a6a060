// Adam (Kingma & Ba 2015) over a flat float parameter buffer.
#pragma once

#include <cstdint>
#include <span>

#include <Eigen/Core>

namespace firefleet::learning {

struct AdamOptions {
  float learning_rate = 1e-4f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float epsilon = 1e-8f;
};

// Keeps the first and second moment estimates (allocated once, num_params floats each).
class Adam {
 public:
  Adam(std::int64_t num_params, const AdamOptions& options);

  const AdamOptions& options() const { return options_; }
  // One update: params -= lr * mhat / (sqrt(vhat) + eps), with bias-corrected moments.
  // params.size() == grad.size() == num_params. Does not allocate.
  void Step(std::span<float> params, std::span<const float> grad);

  // Steps taken so far (the t of the bias correction).
  std::int64_t steps() const { return steps_; }

  // State access for checkpoints: first moments, second moments, step count.
  std::span<float> first_moment() { return {m_.data(), static_cast<size_t>(m_.size())}; }
  std::span<float> second_moment() { return {v_.data(), static_cast<size_t>(v_.size())}; }
  void set_steps(std::int64_t steps) { steps_ = steps; }

 private:
  AdamOptions options_;
  Eigen::VectorXf m_;
  Eigen::VectorXf v_;
  std::int64_t steps_ = 0;
};

}  // namespace firefleet::learning
