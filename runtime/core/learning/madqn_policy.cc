#include "runtime/core/learning/madqn_policy.h"

#include "runtime/core/check.h"
#include "runtime/core/learning/float_env.h"

namespace firefleet::learning {

int ArgMax(const float* q, int n) {
  int best = 0;
  for (int i = 1; i < n; ++i) {
    if (q[i] > q[best]) best = i;
  }
  return best;
}

MadqnPolicy::MadqnPolicy(std::shared_ptr<const QModel> model)
    : model_(std::move(model)), workspace_(model_->net, 128) {}

void MadqnPolicy::Act(std::span<const core::Observation> obs, std::span<core::Move> out) {
  FIREFLEET_THROW_UNLESS(obs.size() == out.size(), "madqn: ", obs.size(), " observations, ",
                         out.size(), " outputs");
  const int n = static_cast<int>(obs.size());
  if (n == 0) return;
  workspace_.Reserve(n);
  const QModel& m = *model_;
  const int features = m.net.input_size();
  auto x = workspace_.input(n);
  for (int i = 0; i < n; ++i) {
    FIREFLEET_THROW_UNLESS(obs[i].image.h == m.camera_h && obs[i].image.w == m.camera_w,
                           "madqn: the model expects a ", m.camera_h, " x ", m.camera_w,
                           " camera, got ", obs[i].image.h, " x ", obs[i].image.w);
    WriteFeatures(m.layout, obs[i], std::span<float>(x.col(i).data(), features));
  }
  {
    ScopedFlushDenormals ftz;
    m.net.Forward(n, workspace_);
  }
  const auto q = workspace_.output(n);
  for (int i = 0; i < n; ++i) out[i] = static_cast<core::Move>(ArgMax(q.col(i).data(), core::kNumMoves));
  last_batch_ = n;
}

}  // namespace firefleet::learning
