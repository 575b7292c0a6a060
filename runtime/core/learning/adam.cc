#include "runtime/core/learning/adam.h"

#include <cmath>

#include "runtime/core/check.h"

namespace firefleet::learning {

Adam::Adam(std::int64_t num_params, const AdamOptions& options)
    : options_(options), m_(Eigen::VectorXf::Zero(num_params)), v_(Eigen::VectorXf::Zero(num_params)) {
  FIREFLEET_THROW_UNLESS(options.learning_rate > 0.0f, "Adam learning rate must be > 0, got ",
                         options.learning_rate);
  FIREFLEET_THROW_UNLESS(options.beta1 >= 0.0f && options.beta1 < 1.0f &&
                             options.beta2 >= 0.0f && options.beta2 < 1.0f,
                         "Adam betas must be in [0, 1), got ", options.beta1, ", ", options.beta2);
}

void Adam::Step(std::span<float> params, std::span<const float> grad) {
  FIREFLEET_THROW_UNLESS(static_cast<Eigen::Index>(params.size()) == m_.size() &&
                             params.size() == grad.size(),
                         "Adam: ", params.size(), " params and ", grad.size(), " gradients for ",
                         m_.size(), " moments");
  ++steps_;
  const float b1 = options_.beta1;
  const float b2 = options_.beta2;
  const double t = static_cast<double>(steps_);
  // Fold both bias corrections into the step size and epsilon (the paper's "efficient" form).
  const float c1 = static_cast<float>(1.0 - std::pow(static_cast<double>(b1), t));
  const float c2 = static_cast<float>(1.0 - std::pow(static_cast<double>(b2), t));
  const float step = options_.learning_rate * std::sqrt(c2) / c1;
  const float eps = options_.epsilon * std::sqrt(c2);
  Eigen::Map<Eigen::VectorXf> p(params.data(), m_.size());
  Eigen::Map<const Eigen::VectorXf> g(grad.data(), m_.size());
  m_ = b1 * m_ + (1.0f - b1) * g;
  v_ = b2 * v_ + (1.0f - b2) * g.cwiseAbs2();
  p.array() -= step * m_.array() / (v_.array().sqrt() + eps);
}

}  // namespace firefleet::learning
