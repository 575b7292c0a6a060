#include "runtime/core/learning/dqn_trainer.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <mutex>
#include <sstream>
#include <thread>

#include "runtime/core/bytes.h"
#include "runtime/core/check.h"
#include "runtime/core/evaluator.h"
#include "runtime/core/learning/dqn_learner.h"
#include "runtime/core/learning/float_env.h"
#include "runtime/core/learning/madqn_policy.h"
#include "runtime/core/learning/train_checkpoint.h"
#include "runtime/core/reward.h"
#include "runtime/core/simulator.h"

namespace firefleet::learning {

// ---------------------------------------------------------------------------------------------
// Hyper-parameters.

TrainConfig TrainConfig::Paper() { return TrainConfig{}; }

TrainConfig TrainConfig::Plus() {
  TrainConfig c;
  c.algo = "madqn-plus";
  c.layout = FeatureLayout::kExtended;
  c.action_rule = ActionRule::kBeaconEconomy;
  // Training episodes keep tank-economy (with their unlimited tanks: the plain argmax), so the
  // six runs are those of the earlier recipe; beacon-economy acts in validation and at run time.
  c.train_action_rule = ActionRule::kTankEconomy;
  c.hidden = {64, 64};
  c.team_sizes = {10, 10, 50};
  c.fire_sizes = {4, 4, 10};
  c.episodes = 300;
  c.runs = 6;
  c.huber = true;
  c.double_dqn = true;
  c.n_step = 3;
  c.learning_rate = 2.5e-4f;
  c.target_sync = 2000;
  c.validate_every = 20;
  c.validate_after = 60;
  c.validation_episodes = 100;
  c.final_candidates = 6;
  c.final_validation_episodes = 400;
  c.selection_margin_cap = 0.05;
  // Validation cells: Table II cells the selection can move (the paper's MADQN win as target).
  using core::RefillMode;
  c.validation_cells = {
      {10, 4, 0, RefillMode::kStation, 0.2763, 0.9048, 0.550},
      {50, 4, 0, RefillMode::kStation, 0.2763, 0.9048, 0.831},
      {10, 10, 0, RefillMode::kStation, 0.2763, 0.9048, 0.045},
      {50, 10, 0, RefillMode::kStation, 0.2763, 0.9048, 0.672},
      {10, 4, 10, RefillMode::kLegacy, 0.2763, 0.9048, 0.212},
      {50, 4, 10, RefillMode::kLegacy, 0.2763, 0.9048, 0.827},
      {50, 4, 10, RefillMode::kLegacy, 0.3, 0.92, 0.589},
  };
  return c;
}

TrainConfig TrainConfig::Robotarium() {
  TrainConfig c = Plus();
  c.algo = "madqn-robotarium";
  c.forest = 10;
  c.u_limit = 2;
  c.start_mode = core::StartMode::kUniform;
  c.team_sizes = {4};
  c.fire_sizes = {1, 2, 3};
  // Fire first in validation, at run time and in the training episodes' greedy moves: with 4
  // agents and a forest update every 2 steps a step not spent on an untreated burning tree is
  // what loses (docs/results.md, "The hardware configuration").
  c.action_rule = ActionRule::kFireFirst;
  c.train_action_rule = ActionRule::kFireFirst;
  // An episode here is ~100 agent steps (~90 updates), so more episodes per run than madqn-plus.
  c.episodes = 1500;
  c.runs = 6;
  c.validate_every = 100;
  c.validate_after = 100;
  c.validation_episodes = 1000;
  c.final_candidates = 6;
  c.final_validation_episodes = 2000;
  c.selection_margin_cap = 1.0;
  // Validation cells: the hardware configuration with 1 x 1, 2 x 2 and 3 x 3 fires; the target
  // is the heuristic's win fraction there (1,000 episodes, seeds 0..999).
  using core::RefillMode;
  c.validation_cells = {
      {4, 1, 0, RefillMode::kStation, 0.2763, 0.9048, 0.459},
      {4, 2, 0, RefillMode::kStation, 0.2763, 0.9048, 0.124},
      {4, 3, 0, RefillMode::kStation, 0.2763, 0.9048, 0.023},
  };
  return c;
}

void TrainConfig::Validate() const {
  FIREFLEET_THROW_UNLESS(forest >= 4, "training forest side must be >= 4, got ", forest);
  FIREFLEET_THROW_UNLESS(u_limit >= 1, "training u_limit must be >= 1, got ", u_limit);
  FIREFLEET_THROW_UNLESS(t_limit >= 1, "training t_limit must be >= 1, got ", t_limit);
  FIREFLEET_THROW_UNLESS(!team_sizes.empty() && !fire_sizes.empty(),
                         "training needs at least one team size and one fire size");
  for (const int k : team_sizes) FIREFLEET_THROW_UNLESS(k >= 1, "team size must be >= 1, got ", k);
  for (const int f : fire_sizes) {
    FIREFLEET_THROW_UNLESS(f >= 1 && f <= forest, "fire size must be in [1, ", forest, "], got ", f);
  }
  for (const int h : hidden) FIREFLEET_THROW_UNLESS(h >= 1, "hidden width must be >= 1, got ", h);
  FIREFLEET_THROW_UNLESS(episodes >= 1, "--episodes must be >= 1, got ", episodes);
  FIREFLEET_THROW_UNLESS(runs >= 1, "--runs must be >= 1, got ", runs);
  FIREFLEET_THROW_UNLESS(replay_capacity >= batch, "replay capacity ", replay_capacity,
                         " is smaller than the batch ", batch);
  FIREFLEET_THROW_UNLESS(prefill >= 0 && prefill <= replay_capacity, "prefill must be in [0, ",
                         replay_capacity, "], got ", prefill);
  FIREFLEET_THROW_UNLESS(batch >= 1, "batch must be >= 1, got ", batch);
  FIREFLEET_THROW_UNLESS(learning_rate > 0.0f, "learning rate must be > 0, got ", learning_rate);
  FIREFLEET_THROW_UNLESS(gamma >= 0.0f && gamma <= 1.0f, "gamma must be in [0, 1], got ", gamma);
  FIREFLEET_THROW_UNLESS(target_sync >= 1, "target sync must be >= 1, got ", target_sync);
  FIREFLEET_THROW_UNLESS(epsilon_start >= 0 && epsilon_start <= 1 && epsilon_end >= 0 &&
                             epsilon_end <= 1,
                         "epsilon must be in [0, 1], got ", epsilon_start, " -> ", epsilon_end);
  FIREFLEET_THROW_UNLESS(epsilon_updates >= 1, "epsilon schedule length must be >= 1, got ",
                         epsilon_updates);
  FIREFLEET_THROW_UNLESS(n_step >= 1 && n_step <= 64, "n-step must be in [1, 64], got ", n_step);
  FIREFLEET_THROW_UNLESS(updates_per_step >= 0, "updates per step must be >= 0, got ",
                         updates_per_step);
  FIREFLEET_THROW_UNLESS(validate_every >= 0, "validate-every must be >= 0, got ", validate_every);
  FIREFLEET_THROW_UNLESS(validate_every == 0 || !validation_cells.empty(),
                         "validation needs at least one validation cell");
  FIREFLEET_THROW_UNLESS(final_candidates >= 1, "final candidates must be >= 1, got ",
                         final_candidates);
  FIREFLEET_THROW_UNLESS(selection_margin_cap >= 0.0, "selection margin cap must be >= 0, got ",
                         selection_margin_cap);
  FIREFLEET_THROW_UNLESS(final_validation_episodes >= 0,
                         "final validation episodes must be >= 0, got ", final_validation_episodes);
  FIREFLEET_THROW_UNLESS(wasted_drop_penalty >= 0.0, "wasted-drop penalty must be >= 0, got ",
                         wasted_drop_penalty);
  FIREFLEET_THROW_UNLESS(limited_wasted_drop_penalty >= 0.0,
                         "limited wasted-drop penalty must be >= 0, got ",
                         limited_wasted_drop_penalty);
  FIREFLEET_THROW_UNLESS(random_explore >= 0.0 && random_explore <= 1.0,
                         "random explore must be in [0, 1], got ", random_explore);
  FIREFLEET_THROW_UNLESS(ignition_penalty >= 0.0, "ignition penalty must be >= 0, got ",
                         ignition_penalty);
  FIREFLEET_THROW_UNLESS(!capacities.empty(), "training needs at least one capacity (0 = unlimited)");
  for (const int d : capacities) FIREFLEET_THROW_UNLESS(d >= 0, "capacity must be >= 0, got ", d);
  FIREFLEET_THROW_UNLESS(!wind_speeds.empty(), "training needs at least one wind speed (0 = none)");
  for (const double v : wind_speeds) {
    FIREFLEET_THROW_UNLESS(std::isfinite(v) && v >= 0.0, "wind speed must be >= 0 m/s, got ", v);
  }
  FIREFLEET_THROW_UNLESS(!ignitions.empty(), "training needs at least one ignition count");
  for (const int k : ignitions) {
    FIREFLEET_THROW_UNLESS(k >= 1, "ignition count must be >= 1, got ", k);
  }
  FIREFLEET_THROW_UNLESS(validation_episodes >= 1, "validation episodes must be >= 1, got ",
                         validation_episodes);
  FIREFLEET_THROW_UNLESS(threads >= 0, "--threads must be >= 0 (0 = one per core), got ", threads);
}

namespace {

template <typename T>
std::string Join(const std::vector<T>& v) {
  std::ostringstream out;
  for (size_t i = 0; i < v.size(); ++i) out << (i ? "," : "") << v[i];
  return out.str();
}

}  // namespace

std::string Describe(const TrainConfig& c) {
  std::ostringstream o;
  o << "algo = " << c.algo << "\n"
    << "forest = " << c.forest << "\n";
  // Printed only when not SPEC's defaults, so the notes (and the bytes) of models trained before
  // these options existed are unchanged.
  if (c.u_limit != 6) o << "u_limit = " << c.u_limit << "\n";
  if (c.start_mode != core::StartMode::kReference) {
    o << "starts = " << core::StartModeName(c.start_mode) << "\n";
  }
  if (c.bounds != core::Bounds::kNone) o << "bounds = " << core::BoundsName(c.bounds) << "\n";
  o
    << "t_limit = " << c.t_limit << "\n"
    << "team_sizes = " << Join(c.team_sizes) << "\n"
    << "fire_sizes = " << Join(c.fire_sizes) << "\n"
    << "capacities = " << Join(c.capacities) << "\n"
    << "limited_refill = " << core::RefillModeName(c.limited_refill) << "\n";
  // Printed only when set, so the notes of models trained before these options are unchanged.
  if (c.wind_speeds != std::vector<double>{0.0}) o << "wind_speeds = " << Join(c.wind_speeds) << "\n";
  if (c.random_wind_direction) o << "random_wind_direction = true\n";
  if (c.ignitions != std::vector<int>{1}) o << "ignitions = " << Join(c.ignitions) << "\n";
  o
    << "features = " << FeatureLayoutName(c.layout) << "\n"
    << "hidden = " << Join(c.hidden) << "\n"
    << "action_rule = " << ActionRuleName(c.action_rule) << "\n"
    << "train_action_rule = " << ActionRuleName(c.train_action_rule) << "\n"
    << "episodes = " << c.episodes << "\n"
    << "runs = " << c.runs << "\n"
    << "seed = " << c.seed << "\n"
    << "replay_capacity = " << c.replay_capacity << "\n"
    << "prefill = " << c.prefill << "\n"
    << "batch = " << c.batch << "\n"
    << "learning_rate = " << c.learning_rate << "\n"
    << "adam_epsilon = " << c.adam_epsilon << "\n"
    << "gamma = " << c.gamma << "\n"
    << "target_sync = " << c.target_sync << "\n"
    << "epsilon = " << c.epsilon_start << " -> " << c.epsilon_end << " over "
    << c.epsilon_updates << " updates (explore = ask the heuristic)\n";
  if (c.random_explore != 0.0) o << "random_explore = " << c.random_explore << "\n";
  o
    << "loss = " << (c.huber ? "huber" : "mse") << "\n"
    << "double_dqn = " << (c.double_dqn ? "true" : "false") << "\n"
    << "n_step = " << c.n_step << "\n"
    << "updates_per_step = " << c.updates_per_step << "\n"
    << "wasted_drop_penalty = " << c.wasted_drop_penalty << "\n"
    << "limited_wasted_drop_penalty = " << c.limited_wasted_drop_penalty << "\n"
    << "terminal_on_empty = " << (c.terminal_on_empty ? "true" : "false") << "\n";
  if (c.ignition_penalty != 0.0) o << "ignition_penalty = " << c.ignition_penalty << "\n";
  o
    << "validate_every = " << c.validate_every << "\n"
    << "validate_after = " << c.validate_after << "\n"
    << "validation_episodes = " << c.validation_episodes << "\n"
    << "validation_seed = " << c.validation_seed << "\n";
  for (const ValidationCell& v : c.validation_cells) {
    o << "validation_cell = agents " << v.agents << " fires " << v.fires << " capacity "
      << v.capacity << " refill " << core::RefillModeName(v.refill) << " p_spread " << v.p_spread
      << " beta " << v.beta << " target_win " << v.target_win << "\n";
  }
  o << "final_candidates = " << c.final_candidates << "\n"
    << "final_validation_episodes = " << c.final_validation_episodes << "\n"
    << "selection_margin_cap = " << c.selection_margin_cap << "\n";
  return o.str();
}

namespace {

// ---------------------------------------------------------------------------------------------
// One agent's pending n-step transitions (a ring of at most n (s, a, r) triples).

class NStepChain {
 public:
  NStepChain(int n, int features) : n_(n), features_(features), states_(n * features), actions_(n), rewards_(n) {}
  int size() const { return size_; }
  bool full() const { return size_ == n_; }
  void Push(std::span<const float> s, int a, float r) {
    const int slot = (start_ + size_) % n_;
    std::copy(s.begin(), s.end(), states_.begin() + slot * features_);
    actions_[slot] = a;
    rewards_[slot] = r;
    ++size_;
  }
  // Adds `r` to the reward of the newest triple (size() >= 1).
  void AddToNewest(float r) { rewards_[(start_ + size_ - 1) % n_] += r; }
  // Emits the oldest triple as an (s, a, R, s', discount) transition and drops it; `bootstrap`
  // false means the episode ended, so the discount is 0.
  void EmitOldest(ReplayBuffer& replay, std::span<const float> next, bool bootstrap, float gamma) {
    float ret = 0.0f;
    float g = 1.0f;
    for (int i = 0; i < size_; ++i) {
      ret += g * rewards_[(start_ + i) % n_];
      g *= gamma;
    }
    replay.Add(std::span<const float>(states_.data() + start_ * features_, features_),
               actions_[start_], ret, next, bootstrap ? g : 0.0f);
    start_ = (start_ + 1) % n_;
    --size_;
  }

 private:
  int n_;
  int features_;
  std::vector<float> states_;
  std::vector<int> actions_;
  std::vector<float> rewards_;
  int start_ = 0;
  int size_ = 0;
};

// ---------------------------------------------------------------------------------------------
// The trainer of one run.

class Run {
 public:
  Run(const TrainConfig& config, int run_index)
      : config_(config),
        features_(FeatureSize(config.layout, 3, 3)),
        rng_(MixSeed(config.seed, run_index)),
        learner_(MakeOptions(config, features_), rng_) {}

  static std::uint64_t MixSeed(std::uint64_t seed, int run) {
    std::uint64_t x = seed * 0x9e3779b97f4a7c15ULL + static_cast<std::uint64_t>(run) + 1;
    return core::Rng::SplitMix64(x);
  }

  static LearnerOptions MakeOptions(const TrainConfig& c, int features) {
    LearnerOptions o;
    o.sizes.push_back(features);
    for (const int h : c.hidden) o.sizes.push_back(h);
    o.sizes.push_back(core::kNumMoves);
    o.replay_capacity = c.replay_capacity;
    o.batch = c.batch;
    o.adam.learning_rate = c.learning_rate;
    o.adam.epsilon = c.adam_epsilon;
    o.target_sync = c.target_sync;
    o.huber = c.huber;
    o.double_dqn = c.double_dqn;
    return o;
  }

  // SPEC §3's reward, with the optional wasted-drop term (TrainConfig::wasted_drop_penalty).
  double TrainingReward(const core::Observation& obs, core::Move move, const core::Forest& forest) const {
    double r = core::Reward(obs, move, forest);
    const double penalty = config_.wasted_drop_penalty +
                           (obs.capacity > 0 && obs.tank >= 0 ? config_.limited_wasted_drop_penalty : 0.0);
    if (penalty > 0.0) {
      const core::Vec2i d = core::Delta(move);
      if (obs.image.AtOffset(d.x, d.y) == core::Tree::kOnFire) {
        const core::Cell cell = core::AgentFrameToCell(forest.height(), obs.p + d);
        if (forest.HasRetardant(cell.row, cell.col)) {
          // Undo SPEC's burning-tree term (+1 on the boundary, -2 inside) and charge the waste.
          const bool boundary = forest.At(cell.row - 1, cell.col) == core::Tree::kHealthy ||
                                forest.At(cell.row + 1, cell.col) == core::Tree::kHealthy ||
                                forest.At(cell.row, cell.col - 1) == core::Tree::kHealthy ||
                                forest.At(cell.row, cell.col + 1) == core::Tree::kHealthy;
          r -= boundary ? 1.0 : -2.0;
          r -= penalty;
        }
      }
    }
    return r;
  }

  DqnLearner& learner() { return learner_; }
  core::Rng& rng() { return rng_; }
  int episode() const { return episode_; }
  void set_episode(int e) { episode_ = e; }

  double Epsilon() const {
    const double frac = std::min(1.0, static_cast<double>(learner_.updates()) / config_.epsilon_updates);
    return config_.epsilon_start + frac * (config_.epsilon_end - config_.epsilon_start);
  }

  // Stores heuristic transitions until the replay buffer holds config.prefill of them.
  void Prefill() {
    while (learner_.replay().size() < config_.prefill) Episode(/*prefill=*/true);
  }

  // One training episode; returns its statistics (validation fields unset). Prefill episodes
  // store heuristic transitions only and stop once the buffer holds config.prefill.
  EpisodeStats Episode(bool prefill = false) {
    const core::WorldConfig wc = DrawEpisodeWorld();
    core::Simulation sim(wc, rng_());
    EpisodeBuffers e(wc.agents, config_.n_step, features_, learner_.online());
    const auto start = std::chrono::steady_clock::now();
    const std::int64_t updates_before = learner_.updates();
    // The features, the reward and the heuristic never read the interval memory; only some
    // greedy rules do, so the episode keeps it only for those (the same moves either way).
    const bool memory = ReadsIntervalMemory(config_.train_action_rule);
    while (!sim.Done()) {
      const std::vector<core::Observation>& obs = sim.Sense(memory);
      CompleteTransitions(obs, e);
      if (prefill && learner_.replay().size() >= config_.prefill) return {};
      ChooseMoves(obs, prefill ? 1.0 : Epsilon(), e);
      StepWorld(obs, sim, e);
      // One gradient update per agent step, once the replay buffer is pre-filled.
      if (!prefill && learner_.replay().size() >= std::max(config_.prefill, 1)) Learn(e);
    }
    EndTransitions(sim, memory, e);
    if (prefill) return {};
    ++episode_;
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EpisodeStats s;
    s.episode = episode_;
    s.agents = wc.agents;
    s.fires = wc.fires;
    s.reward = e.reward_sum;
    s.mean_loss = e.loss_count ? e.loss_sum / e.loss_count : 0.0;
    s.epsilon = Epsilon();
    s.f = sim.world().forest().HealthyFraction();
    s.updates = learner_.updates();
    s.updates_per_s = dt > 0 ? (learner_.updates() - updates_before) / dt : 0.0;
    return s;
  }

 private:
  // What one episode keeps between its steps: every agent's features (one column each), its
  // pending n-step transitions, the moves, the forward pass's workspace and the sums reported.
  struct EpisodeBuffers {
    EpisodeBuffers(int agents, int n_step, int features, const Mlp& net)
        : chains(agents, NStepChain(n_step, features)),
          feats(features, agents),
          ws(net, agents),
          moves(agents) {}
    std::span<float> Features(int k) {
      return std::span<float>(feats.col(k).data(), static_cast<std::size_t>(feats.rows()));
    }
    std::vector<NStepChain> chains;
    MatrixXf feats;
    MlpWorkspace ws;
    std::vector<int> active;  // the agents with c = true this step
    std::vector<core::Move> moves;
    double reward_sum = 0.0;
    double loss_sum = 0.0;
    std::int64_t loss_count = 0;
  };

  // The episode's world: team size, fire size and (when their lists are given) capacity, wind and
  // ignitions drawn.
  core::WorldConfig DrawEpisodeWorld() {
    core::WorldConfig wc;
    wc.forest.height = wc.forest.width = config_.forest;
    wc.agents = config_.team_sizes[rng_.UniformInt(config_.team_sizes.size())];
    wc.fires = config_.fire_sizes[rng_.UniformInt(config_.fire_sizes.size())];
    if (config_.capacities.size() > 1 || config_.capacities[0] != 0) {
      // Drawn only when the list is not the default {0}, so older configurations replay their
      // random streams unchanged.
      wc.capacity = config_.capacities[rng_.UniformInt(config_.capacities.size())];
      wc.refill = config_.limited_refill;
    }
    // Issue 25's worlds, each drawn only when its list is set (the same rule as capacities).
    if (config_.wind_speeds != std::vector<double>{0.0}) {
      wc.forest.wind_speed = config_.wind_speeds[rng_.UniformInt(config_.wind_speeds.size())];
    }
    if (config_.random_wind_direction && wc.forest.wind_speed > 0.0) {
      wc.forest.wind_direction = 360.0 * rng_.UniformDouble();
    }
    if (config_.ignitions != std::vector<int>{1}) {
      wc.ignitions = config_.ignitions[rng_.UniformInt(config_.ignitions.size())];
    }
    wc.t_limit = config_.t_limit;
    wc.u_limit = config_.u_limit;
    wc.start_mode = config_.start_mode;
    wc.bounds = config_.bounds;
    return wc;
  }

  // This step's features, and with them s' of last step's pending transitions; an agent that
  // left the fire (c reset) ends its chain.
  void CompleteTransitions(const std::vector<core::Observation>& obs, EpisodeBuffers& e) {
    const int agents = static_cast<int>(e.chains.size());
    for (int k = 0; k < agents; ++k) WriteFeatures(config_.layout, obs[k], e.Features(k));
    for (int k = 0; k < agents; ++k) {
      NStepChain& chain = e.chains[k];
      if (chain.full()) chain.EmitOldest(learner_.replay(), e.Features(k), true, config_.gamma);
      if (!obs[k].memory) {
        const bool bootstrap = !config_.terminal_on_empty;
        while (chain.size() > 0) {
          chain.EmitOldest(learner_.replay(), e.Features(k), bootstrap, config_.gamma);
        }
      }
    }
  }

  // Act: approach while c is false; with c true ask the heuristic with probability epsilon,
  // else take the greedy move of one batched forward pass over all active agents.
  void ChooseMoves(const std::vector<core::Observation>& obs, double eps, EpisodeBuffers& e) {
    e.active.clear();
    for (int k = 0; k < static_cast<int>(e.moves.size()); ++k) {
      if (obs[k].memory) {
        e.active.push_back(k);
      } else {
        e.moves[k] = core::ApproachMove(obs[k].p, obs[k].q_fire);
      }
    }
    if (e.active.empty()) return;
    const int n = static_cast<int>(e.active.size());
    if (eps < 1.0) {
      for (int i = 0; i < n; ++i) e.ws.input(n).col(i) = e.feats.col(e.active[i]);
      learner_.online().Forward(n, e.ws);
    }
    const auto q = std::as_const(e.ws).output(n);
    for (int i = 0; i < n; ++i) {
      const int k = e.active[i];
      if (rng_.UniformDouble() < eps) {
        // random_explore is drawn only when set, so older configurations keep their stream.
        e.moves[k] = config_.random_explore > 0.0 && rng_.UniformDouble() < config_.random_explore
                         ? static_cast<core::Move>(rng_.UniformInt(core::kNumMoves))
                         : core::HeuristicMove(obs[k]);
      } else {
        e.moves[k] = static_cast<core::Move>(
            ChooseAllowedMove(config_.train_action_rule, obs[k], q.col(i).data()));
      }
    }
  }

  // Moves the agents and the fire; each active agent's (s, a, r) joins its chain.
  void StepWorld(const std::vector<core::Observation>& obs, core::Simulation& sim,
                 EpisodeBuffers& e) {
    // The brains keep every move in the world's frame (--bounds): the transitions store the
    // executed move, with its reward, not the one asked for.
    const std::vector<core::Decision>& decisions = sim.Commit(e.moves);
    for (const int k : e.active) {
      const core::Move executed = decisions[k].move;
      const double r = TrainingReward(obs[k], executed, sim.world().forest());
      e.reward_sum += r;
      e.chains[k].Push(e.Features(k), core::Index(executed), static_cast<float>(r));
    }
    const int healthy_before = sim.world().forest().healthy();
    const bool updated = sim.Apply({});
    if (updated && config_.ignition_penalty > 0.0) {
      const int ignited = healthy_before - sim.world().forest().healthy();
      const auto r = static_cast<float>(-config_.ignition_penalty * ignited);
      for (const int k : e.active) {
        e.chains[k].AddToNewest(r);
        e.reward_sum += r;
      }
    }
  }

  void Learn(EpisodeBuffers& e) {
    for (int u = 0; u < config_.updates_per_step; ++u) {
      e.loss_sum += learner_.Update(rng_);
      ++e.loss_count;
    }
  }

  // Episode end: a burnt-out fire is terminal; a t_limit cut bootstraps from the last state.
  void EndTransitions(core::Simulation& sim, bool memory, EpisodeBuffers& e) {
    const bool truncated = sim.world().Truncated();
    const std::vector<core::Observation>& last = sim.Sense(memory);
    for (int k = 0; k < static_cast<int>(e.chains.size()); ++k) {
      WriteFeatures(config_.layout, last[k], e.Features(k));
      while (e.chains[k].size() > 0) {
        e.chains[k].EmitOldest(learner_.replay(), e.Features(k), truncated, config_.gamma);
      }
    }
  }

 public:

  void Save(core::ByteWriter& b) {
    b.Put<std::int32_t>(episode_);
    b.Put<std::int64_t>(learner_.updates());
    b.Put(rng_.state());
    b.PutFloats(learner_.online().params());
    b.PutFloats(learner_.target().params());
    b.PutFloats(learner_.adam().first_moment());
    b.PutFloats(learner_.adam().second_moment());
    b.Put<std::int64_t>(learner_.adam().steps());
    const ReplayBuffer& r = learner_.replay();
    b.Put<std::int64_t>(r.size());
    b.Put<std::int64_t>(r.head());
    b.Put<std::int64_t>(r.added());
    for (std::int64_t i = 0; i < r.size(); ++i) {
      b.PutRaw(r.state(i).data(), sizeof(float) * features_);
      b.PutRaw(r.next_state(i).data(), sizeof(float) * features_);
      b.Put<std::uint8_t>(static_cast<std::uint8_t>(r.action(i)));
      b.Put(r.reward(i));
      b.Put(r.discount(i));
    }
  }

  void Load(core::ByteReader& c) {
    episode_ = c.Get<std::int32_t>();
    learner_.set_updates(c.Get<std::int64_t>());
    rng_.set_state(c.Get<std::array<std::uint64_t, 4>>());
    c.GetFloats(learner_.online().params());
    c.GetFloats(learner_.target().params());
    c.GetFloats(learner_.adam().first_moment());
    c.GetFloats(learner_.adam().second_moment());
    learner_.adam().set_steps(c.Get<std::int64_t>());
    ReplayBuffer& r = learner_.replay();
    const auto size = c.Get<std::int64_t>();
    const auto head = c.Get<std::int64_t>();
    const auto added = c.Get<std::int64_t>();
    FIREFLEET_THROW_UNLESS(size >= 0 && size <= r.capacity(), "checkpoint: bad replay size ", size);
    for (std::int64_t i = 0; i < size; ++i) {
      c.GetRaw(r.mutable_state(i), sizeof(float) * features_);
      c.GetRaw(r.mutable_next_state(i), sizeof(float) * features_);
      const auto a = c.Get<std::uint8_t>();
      const auto rew = c.Get<float>();
      const auto disc = c.Get<float>();
      r.SetScalars(i, a, rew, disc);
    }
    r.RestoreCounters(size, head, added);
  }

 private:
  const TrainConfig& config_;
  int features_;
  core::Rng rng_;
  DqnLearner learner_;
  int episode_ = 0;
};

core::WorldConfig ValidationWorld(const TrainConfig& c, const ValidationCell& v) {
  core::WorldConfig wc;
  wc.forest.height = wc.forest.width = c.forest;
  wc.forest.p_spread = v.p_spread;
  wc.forest.beta = v.beta;
  wc.agents = v.agents;
  wc.fires = v.fires;
  wc.capacity = v.capacity;
  wc.refill = v.refill;
  wc.u_limit = c.u_limit;
  wc.start_mode = c.start_mode;
  wc.bounds = c.bounds;
  return wc;
}

QModel MakeModel(const TrainConfig& c, const Mlp& net, const std::string& extra) {
  QModel m;
  m.layout = c.layout;
  m.action_rule = c.action_rule;
  m.camera_h = 3;
  m.camera_w = 3;
  m.net = net;
  m.notes = "firefleet train\n" + Describe(c) + extra;
  return m;
}

// Offers `cand` to a pool of at most `keep` candidates sorted best first. A candidate is kept when
// it beats the worst kept one; equal scores keep the earlier (lower run, then episode). So the
// pool ends as the `keep` best by (score, earlier first) whatever the order of the offers: per-run
// pools merged give the pool of the runs trained one after the other.
void Offer(std::vector<Candidate>& pool, Candidate cand, int keep) {
  const auto better = [](const Candidate& a, const Candidate& b) {
    if (a.score != b.score) return a.score > b.score;
    return a.run != b.run ? a.run < b.run : a.episode < b.episode;
  };
  if (static_cast<int>(pool.size()) >= keep && !better(cand, pool.back())) return;
  pool.insert(std::upper_bound(pool.begin(), pool.end(), cand, better), std::move(cand));
  if (static_cast<int>(pool.size()) > keep) pool.pop_back();
}

}  // namespace

// Selection score of per-cell win fractions: the mean margin over the targets (each capped at
// selection_margin_cap) minus the mean shortfall, so a cell below its target costs twice what a
// cell above it earns.
double SelectionScore(const TrainConfig& config, const std::vector<double>& wins) {
  double margin = 0.0;
  double shortfall = 0.0;
  for (size_t i = 0; i < wins.size(); ++i) {
    const double d = wins[i] - config.validation_cells[i].target_win;
    margin += std::min(d, config.selection_margin_cap);
    shortfall += std::max(0.0, -d);
  }
  return (margin - shortfall) / std::max<size_t>(1, wins.size());
}

namespace {

// One Train() call: config.runs independent runs (own seed, own learner), trained in parallel,
// checkpointed as they go, then the final selection. Reads top to bottom as Train() calls it:
// Resume -> TrainRuns (each run: start or restore -> prefill -> episodes, each validated and
// checkpointed when due -> finish) -> Select.
class Trainer {
 public:
  Trainer(const TrainConfig& config, const TrainHooks& hooks)
      : config_(config),
        hooks_(hooks),
        start_(std::chrono::steady_clock::now()),
        config_hash_(HashOf(Describe(config))),
        threads_(config.threads > 0
                     ? config.threads
                     : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()))),
        keep_(std::max(1, config.final_candidates)) {
    state_.records.resize(config.runs);
  }

  // ---- resume: the records (and the time trained) of the checkpoint, when asked to ----
  void Resume() {
    if (hooks_.resume && !hooks_.checkpoint_path.empty()) {
      LoadTrainCheckpoint(hooks_.checkpoint_path, config_hash_, state_);
    }
    for (const RunRecord& rec : state_.records) {
      for (const Candidate& cand : rec.pool) NoteScore(cand.score);
    }
  }

  // ---- the runs: independent, so they train in parallel (each worker takes the next) ----
  void TrainRuns() {
    std::vector<int> todo;
    for (int r = 0; r < config_.runs; ++r) {
      if (state_.records[r].state != RunRecord::kFinished) todo.push_back(r);
    }
    const int workers = std::max(1, std::min(threads_, static_cast<int>(todo.size())));
    const int eval_threads = std::max(1, threads_ / workers);
    std::atomic<size_t> next{0};
    auto worker = [&] {
      try {
        ScopedFlushDenormals worker_ftz;  // per-thread flags: the same arithmetic on every thread
        for (size_t i = next.fetch_add(1); i < todo.size() && !stop_; i = next.fetch_add(1)) {
          TrainRun(todo[i], eval_threads);
        }
      } catch (...) {
        std::lock_guard lock(mutex_);
        if (!failure_) failure_ = std::current_exception();
        stop_ = true;
      }
    };
    std::vector<std::thread> pool_threads;
    for (int i = 1; i < workers; ++i) pool_threads.emplace_back(worker);
    worker();
    for (std::thread& t : pool_threads) t.join();
    if (failure_) std::rethrow_exception(failure_);
  }

  // ---- final selection: re-evaluate the pool on fresh validation seeds, keep the best ----
  TrainResult Select() {
    TrainResult result;
    std::vector<Candidate> pool;
    for (RunRecord& rec : state_.records) {
      for (Candidate& cand : rec.pool) Offer(pool, std::move(cand), keep_);
      result.updates += rec.updates;
    }
    result.episodes = config_.runs * config_.episodes;
    Mlp net(Run::MakeOptions(config_, FeatureSize(config_.layout, 3, 3)).sizes);
    if (!pool.empty()) {
      SelectFromPool(pool, net, result);
    } else {
      const std::vector<float>& last = state_.records.back().final_params;
      std::copy(last.begin(), last.end(), net.params().begin());
      result.model = MakeModel(config_, net, "selected = final network of the last run\n");
    }
    result.wall_s = WallSeconds();
    return result;
  }

 private:
  static std::uint64_t HashOf(const std::string& text) {
    return core::Fnv1a64({reinterpret_cast<const std::uint8_t*>(text.data()), text.size()});
  }

  double WallSeconds() const {
    return state_.wall_s +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

  // Progress only: whether `score` is the best screening score so far (mutex held, or before
  // the workers start).
  bool NoteScore(double score) {
    const bool best = !any_seen_ || score > best_seen_;
    if (best) best_seen_ = score;
    any_seen_ = true;
    return best;
  }

  // Greedy evaluation of `net` on every validation cell (held-out seeds from `seed`).
  // Evaluate's results do not depend on its thread count.
  std::vector<double> Validate(const Mlp& net, std::uint64_t seed, int episodes,
                               int eval_threads) const {
    auto model = std::make_shared<const QModel>(MakeModel(config_, net, ""));
    const core::PolicyFactory factory = [model] { return std::make_unique<MadqnPolicy>(model); };
    std::vector<double> wins;
    for (size_t i = 0; i < config_.validation_cells.size(); ++i) {
      const core::EvalSummary e =
          core::Evaluate(ValidationWorld(config_, config_.validation_cells[i]), factory,
                         seed + 1'000'000 * i, episodes, eval_threads);
      wins.push_back(e.win);
    }
    return wins;
  }

  // Run `r` from its checkpoint snapshot (and its pool then) when it was running, else fresh.
  std::unique_ptr<Run> StartRun(int r, std::vector<Candidate>& pool) {
    auto run = std::make_unique<Run>(config_, r);
    std::lock_guard lock(mutex_);
    RunRecord& rec = state_.records[r];
    if (rec.state == RunRecord::kRunning) {
      core::ByteReader c(rec.snapshot, "checkpoint " + hooks_.checkpoint_path);
      run->Load(c);
      pool = rec.pool;
      rec.snapshot_pool = rec.pool;
    } else {
      rec.pool.clear();
      rec.state = RunRecord::kRunning;
    }
    return run;
  }

  bool ValidationDue(int episode) const {
    return config_.validate_every > 0 && episode >= config_.validate_after &&
           (episode % config_.validate_every == 0 || episode == config_.episodes);
  }

  // Screens the run's online network on the validation seeds; a good one joins `pool`.
  void ValidateEpisode(Run& run, int eval_threads, EpisodeStats& s, std::vector<Candidate>& pool) {
    s.validation_wins = Validate(run.learner().online(), config_.validation_seed,
                                 config_.validation_episodes, eval_threads);
    s.validated = true;
    s.validation_score = SelectionScore(config_, s.validation_wins);
    const std::span<const float> p = run.learner().online().params();
    Offer(pool, {s.validation_score, s.run, s.episode, {p.begin(), p.end()}}, keep_);
  }

  // Records the episode (pool, progress hook) and writes the checkpoint when due. Returns false
  // when another worker failed (the run stops).
  bool EndEpisode(Run& run, EpisodeStats& s, const std::vector<Candidate>& pool) {
    const bool checkpoint = !hooks_.checkpoint_path.empty() && hooks_.checkpoint_every > 0 &&
                            s.episode % hooks_.checkpoint_every == 0;
    core::ByteWriter snapshot;
    if (checkpoint) run.Save(snapshot);  // outside the lock: the replay buffer is large
    std::lock_guard lock(mutex_);
    if (stop_) return false;
    RunRecord& rec = state_.records[s.run];
    rec.pool = pool;
    if (s.validated) s.new_best = NoteScore(s.validation_score);
    if (hooks_.on_episode) hooks_.on_episode(s);
    if (checkpoint) {
      rec.snapshot = std::move(snapshot.bytes());
      rec.snapshot_pool = pool;
      SaveTrainCheckpoint(hooks_.checkpoint_path, config_hash_, WallSeconds(), state_.records);
    }
    return true;
  }

  // A finished run keeps its updates (and, the last run, its final network); no snapshot.
  void FinishRun(int r, Run& run) {
    std::lock_guard lock(mutex_);
    RunRecord& rec = state_.records[r];
    rec.state = RunRecord::kFinished;
    rec.updates = run.learner().updates();
    if (r == config_.runs - 1) {
      const std::span<const float> p = run.learner().online().params();
      rec.final_params.assign(p.begin(), p.end());
    }
    rec.snapshot.clear();
    rec.snapshot.shrink_to_fit();
    rec.snapshot_pool.clear();
  }

  // Run `r`: prefill, then its episodes to config.episodes.
  void TrainRun(int r, int eval_threads) {
    std::vector<Candidate> pool;  // this worker's copy of the record's pool
    const std::unique_ptr<Run> run = StartRun(r, pool);
    if (run->episode() == 0) run->Prefill();
    while (run->episode() < config_.episodes) {
      EpisodeStats s = run->Episode();
      s.run = r;
      if (ValidationDue(s.episode)) ValidateEpisode(*run, eval_threads, s, pool);
      if (!EndEpisode(*run, s, pool)) return;
    }
    FinishRun(r, *run);
  }

  // The best of `pool` re-evaluated on final_validation_episodes fresh seeds per cell (or by
  // its screening score), into `net` and `result`; every candidate is listed in the notes.
  void SelectFromPool(const std::vector<Candidate>& pool, Mlp& net, TrainResult& result) const {
    std::ostringstream extra;
    double best = 0.0;
    int best_k = -1;
    for (size_t k = 0; k < pool.size(); ++k) {
      std::copy(pool[k].params.begin(), pool[k].params.end(), net.params().begin());
      const std::vector<double> final_wins =
          config_.final_validation_episodes > 0
              ? Validate(net, config_.validation_seed + 500'000,
                         config_.final_validation_episodes, threads_)
              : std::vector<double>{};
      const double score = final_wins.empty() ? pool[k].score : SelectionScore(config_, final_wins);
      extra << "candidate = run " << pool[k].run << " episode " << pool[k].episode
            << " screening " << pool[k].score << " final " << score << " wins";
      for (const double w : final_wins) extra << " " << w;
      extra << "\n";
      if (hooks_.on_candidate) {
        hooks_.on_candidate(pool[k].run, pool[k].episode, pool[k].score, score, final_wins);
      }
      if (best_k < 0 || score > best) {
        best = score;
        best_k = static_cast<int>(k);
      }
    }
    std::copy(pool[best_k].params.begin(), pool[best_k].params.end(), net.params().begin());
    result.selected = true;
    result.best_score = best;
    result.best_run = pool[best_k].run;
    result.best_episode = pool[best_k].episode;
    extra << "selected = run " << result.best_run << " episode " << result.best_episode
          << " score " << best << "\n";
    result.model = MakeModel(config_, net, extra.str());
  }

  const TrainConfig& config_;
  const TrainHooks& hooks_;
  const std::chrono::steady_clock::time_point start_;
  const std::uint64_t config_hash_;
  const int threads_;
  const int keep_;  // candidates kept for the final selection
  // Shared between the run workers, guarded by `mutex_`: the records, the hooks, the checkpoint
  // file, the best screening score so far (progress only) and the first failure.
  std::mutex mutex_;
  TrainState state_;
  double best_seen_ = 0.0;
  bool any_seen_ = false;
  std::exception_ptr failure_;
  std::atomic<bool> stop_{false};
};

}  // namespace

TrainResult Train(const TrainConfig& config, const TrainHooks& hooks) {
  config.Validate();
  ScopedFlushDenormals ftz;
  Trainer trainer(config, hooks);
  trainer.Resume();
  trainer.TrainRuns();
  return trainer.Select();
}

}  // namespace firefleet::learning
