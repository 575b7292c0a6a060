#include "runtime/core/learning/dqn_learner.h"

#include <algorithm>
#include <cmath>

#include "runtime/core/check.h"
#include "runtime/core/learning/madqn_policy.h"

namespace firefleet::learning {

double TdLoss(const Eigen::Ref<const MatrixXf>& q, std::span<const int> actions,
              std::span<const float> targets, bool huber, Eigen::Ref<MatrixXf> dloss) {
  const int batch = static_cast<int>(q.cols());
  dloss.setZero();
  double loss = 0.0;
  for (int b = 0; b < batch; ++b) {
    const float d = q(actions[b], b) - targets[b];
    if (huber) {
      const float a = std::abs(d);
      loss += a <= 1.0f ? 0.5 * d * d : a - 0.5;
      dloss(actions[b], b) = std::clamp(d, -1.0f, 1.0f) / batch;
    } else {
      loss += static_cast<double>(d) * d;
      dloss(actions[b], b) = 2.0f * d / batch;
    }
  }
  return loss / batch;
}

DqnLearner::DqnLearner(const LearnerOptions& options, core::Rng& init_rng)
    : options_(options),
      online_(options.sizes),
      target_(options.sizes),
      adam_(online_.num_params(), options.adam),
      replay_(options.replay_capacity, options.sizes.front()),
      ws_online_(online_, options.batch),
      ws_next_(online_, options.batch),
      ws_target_(online_, options.batch),
      grad_(VectorXf::Zero(online_.num_params())),
      actions_(options.batch),
      rewards_(options.batch),
      discounts_(options.batch),
      targets_(options.batch) {
  FIREFLEET_THROW_UNLESS(options.batch >= 1, "batch size must be >= 1, got ", options.batch);
  FIREFLEET_THROW_UNLESS(options.target_sync >= 1, "target sync must be >= 1 updates, got ",
                         options.target_sync);
  online_.Initialize(init_rng);
  SyncTarget();
}

void DqnLearner::SyncTarget() {
  std::copy(online_.params().begin(), online_.params().end(), target_.params().begin());
}

double DqnLearner::Update(core::Rng& rng) {
  const int n = options_.batch;
  const int actions = online_.output_size();
  replay_.Sample(rng, n, ws_online_.input(n), ws_target_.input(n), actions_, rewards_, discounts_);

  // Bootstrap values of s' from the target network (Double DQN: the online network picks a*).
  target_.Forward(n, ws_target_);
  const auto q_target = ws_target_.output(n);
  if (options_.double_dqn) {
    ws_next_.input(n) = ws_target_.input(n);
    online_.Forward(n, ws_next_);
  }
  const auto q_next = std::as_const(ws_next_).output(n);
  for (int b = 0; b < n; ++b) {
    const int a_star = options_.double_dqn ? ArgMax(q_next.col(b).data(), actions)
                                           : ArgMax(q_target.col(b).data(), actions);
    // TD target: y = R + gamma^n * (1 - done) * Q_target(s', a*); `discounts_` holds
    // gamma^n (0 once the episode ended), R the discounted n-step reward sum.
    targets_[b] = rewards_[b] + discounts_[b] * q_target(a_star, b);
  }

  online_.Forward(n, ws_online_);
  const double loss = TdLoss(std::as_const(ws_online_).output(n), actions_, targets_,
                             options_.huber, ws_online_.output_grad(n));
  const std::span<float> grad(grad_.data(), static_cast<size_t>(grad_.size()));
  online_.Backward(n, ws_online_, grad);
  adam_.Step(online_.params(), grad);

  ++updates_;
  if (updates_ % options_.target_sync == 0) SyncTarget();
  return loss;
}

}  // namespace firefleet::learning
