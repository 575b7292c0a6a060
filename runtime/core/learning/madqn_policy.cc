#include "runtime/core/learning/madqn_policy.h"

#include <algorithm>
#include <cstdlib>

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

std::uint32_t TankEconomyAllows(const core::Observation& obs) {
  constexpr std::uint32_t kAll = (1u << core::kNumMoves) - 1;
  if (obs.capacity <= 0 || obs.tank < 0) return kAll;
  std::uint32_t allowed = kAll;
  for (int m = 0; m < core::kNumMoves; ++m) {
    const core::Vec2i d = core::Delta(static_cast<core::Move>(m));
    if (obs.image.AtOffset(d.x, d.y) != core::Tree::kOnFire) continue;
    const bool stay = d.x == 0 && d.y == 0;
    bool excluded = stay;
    if (obs.nearest) {
      const core::Vec2i target = obs.p + d;
      const int gap = std::max(std::abs(obs.nearest->p.x - target.x),
                               std::abs(obs.nearest->p.y - target.y));
      // The neighbour stands there (it treated that tree), or it is next to the target and
      // this agent is the one that must yield (both would likely treat the same tree).
      excluded = excluded || gap == 0 || (gap <= 1 && core::MustYield(obs));
    }
    if (excluded) allowed &= ~(1u << m);
  }
  return allowed;
}

int ChooseMove(ActionRule rule, const core::Observation& obs, const float* q) {
  if (rule == ActionRule::kArgmax) return ArgMax(q, core::kNumMoves);
  const std::uint32_t allowed = TankEconomyAllows(obs);
  int best = -1;
  for (int m = 0; m < core::kNumMoves; ++m) {
    if (!(allowed >> m & 1u)) continue;
    if (best < 0 || q[m] > q[best]) best = m;
  }
  // Every move excluded (a yielding agent inside a burning patch next to its neighbour): argmax.
  return best >= 0 ? best : ArgMax(q, core::kNumMoves);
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
  for (int i = 0; i < n; ++i) {
    out[i] = static_cast<core::Move>(ChooseMove(m.action_rule, obs[i], q.col(i).data()));
  }
  last_batch_ = n;
}

}  // namespace firefleet::learning
