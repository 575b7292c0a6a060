#include "runtime/core/learning/madqn_policy.h"

#include <algorithm>
#include <cstdlib>
#include <limits>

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

namespace {

constexpr std::uint32_t kAllMoves = (1u << core::kNumMoves) - 1;

bool Finite(const core::Observation& obs) { return obs.capacity > 0 && obs.tank >= 0; }

bool TargetBurns(const core::Observation& obs, int m) {
  const core::Vec2i d = core::Delta(static_cast<core::Move>(m));
  return obs.image.AtOffset(d.x, d.y) == core::Tree::kOnFire;
}

// Moves onto a burning tree excluded because `treated(m, gap)` says a dump there is already made
// in this interval (gap = Chebyshev distance from the target to the nearest agent, -1 without
// one), or, with a finite tank, because this agent must yield (e = 1) and the nearest agent is
// within one cell of the target (both would likely treat the same tree in the same step).
template <class Treated>
std::uint32_t Excluded(const core::Observation& obs, Treated treated) {
  std::uint32_t excluded = 0;
  for (int m = 0; m < core::kNumMoves; ++m) {
    if (!TargetBurns(obs, m)) continue;
    int gap = -1;
    if (obs.nearest) {
      const core::Vec2i target = obs.p + core::Delta(static_cast<core::Move>(m));
      gap = std::max(std::abs(obs.nearest->p.x - target.x), std::abs(obs.nearest->p.y - target.y));
    }
    const bool yield = Finite(obs) && gap >= 0 && gap <= 1 && core::MustYield(obs);
    if (treated(m, gap) || yield) excluded |= 1u << m;
  }
  return excluded;
}

// The best of `q` over the moves in `mask` (ties to the lower index), -1 if the mask is empty.
int BestOf(const float* q, std::uint32_t mask) {
  int best = -1;
  for (int m = 0; m < core::kNumMoves; ++m) {
    if ((mask >> m & 1u) && (best < 0 || q[m] > q[best])) best = m;
  }
  return best;
}

}  // namespace

std::uint32_t TankEconomyAllows(const core::Observation& obs) {
  if (!Finite(obs)) return kAllMoves;
  // Treated: the agent's own tree (it dumped there when it arrived) and the nearest agent's.
  return kAllMoves & ~Excluded(obs, [](int m, int gap) {
           return static_cast<core::Move>(m) == core::Move::kStay || gap == 0;
         });
}

std::uint32_t BeaconEconomyAllows(const core::Observation& obs) {
  // Treated: what the interval memory says (AgentBrain::Sense(obs, heard)), whatever the tank.
  return kAllMoves & ~Excluded(obs, [&obs](int m, int) { return (obs.treated >> m & 1u) != 0; });
}

std::uint32_t FireFirstAllows(const core::Observation& obs) {
  // Beacon-economy's memory, and the yield part whatever the tank: a robot that must yield does
  // not go for a burning tree next to its nearest neighbour (the two would share a cell or
  // treat the same tree).
  return kAllMoves & ~Excluded(obs, [&obs](int m, int gap) {
           return (obs.treated >> m & 1u) != 0 || (gap >= 0 && gap <= 1 && core::MustYield(obs));
         });
}

int ChooseMove(ActionRule rule, const core::Observation& obs, const float* q) {
  const int argmax = ArgMax(q, core::kNumMoves);
  if (rule == ActionRule::kArgmax) return argmax;
  if (rule == ActionRule::kTankEconomy) {
    const int best = BestOf(q, TankEconomyAllows(obs));
    // Every move excluded (a yielding agent inside a burning patch next to its neighbour).
    return best >= 0 ? best : argmax;
  }
  // Beacon economy: keep the network's move unless it is excluded; then the best burning tree
  // still allowed (the dump the agent meant to make, on a tree that needs it), else the best
  // allowed move, else (everything excluded) the network's move.
  const std::uint32_t allowed =
      rule == ActionRule::kFireFirst ? FireFirstAllows(obs) : BeaconEconomyAllows(obs);
  std::uint32_t burning = 0;
  for (int m = 0; m < core::kNumMoves; ++m) {
    if (TargetBurns(obs, m)) burning |= 1u << m;
  }
  // Fire first: an allowed burning tree whenever one is in reach, the best-Q of them; otherwise
  // the same steps as beacon-economy over its own allowed set.
  if (rule == ActionRule::kFireFirst) {
    const int fire = BestOf(q, allowed & burning);
    if (fire >= 0) return fire;
  }
  if (allowed >> argmax & 1u) return argmax;
  int best = BestOf(q, allowed & burning);
  if (best < 0) best = BestOf(q, allowed);
  return best >= 0 ? best : argmax;
}

int ChooseAllowedMove(ActionRule rule, const core::Observation& obs, const float* q) {
  if (obs.allowed == core::kAllMovesMask || obs.allowed == 0) return ChooseMove(rule, obs, q);
  float masked[core::kNumMoves];
  for (int m = 0; m < core::kNumMoves; ++m) {
    masked[m] = (obs.allowed >> m & 1u) ? q[m] : -std::numeric_limits<float>::infinity();
  }
  return ChooseMove(rule, obs, masked);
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
    out[i] = static_cast<core::Move>(ChooseAllowedMove(m.action_rule, obs[i], q.col(i).data()));
  }
  last_batch_ = n;
}

bool ReadsIntervalMemory(ActionRule rule) {
  return rule == ActionRule::kBeaconEconomy || rule == ActionRule::kFireFirst;
}

bool MadqnPolicy::needs_interval_memory() const { return ReadsIntervalMemory(model_->action_rule); }

}  // namespace firefleet::learning
