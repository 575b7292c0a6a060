#include "tools/python/src/batched_worlds.h"

#include <algorithm>

#include "runtime/core/check.h"
#include "runtime/core/learning/madqn_policy.h"
#include "runtime/core/reward.h"

namespace firefleet::python {

void EnvOptions::Validate() const {
  world.Validate();
  FIREFLEET_THROW_UNLESS(world.agents >= 1, "agents must be >= 1 for an environment, got ",
                         world.agents);
}

// ---- WorkerPool -----------------------------------------------------------------------------

WorkerPool::WorkerPool(int threads) {
  FIREFLEET_THROW_UNLESS(threads >= 1 && threads <= 256, "threads must be in [1, 256], got ",
                         threads);
  for (int t = 1; t < threads; ++t) workers_.emplace_back([this, t] { WorkerLoop(t); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard lock(mutex_);
    stop_.store(true);
  }
  start_.notify_all();
  for (std::thread& w : workers_) w.join();
}

namespace {
// The range of thread `t` of `threads` over [0, n).
std::pair<int, int> RangeOf(int t, int threads, int n) {
  const auto begin = static_cast<int>(static_cast<long long>(n) * t / threads);
  const auto end = static_cast<int>(static_cast<long long>(n) * (t + 1) / threads);
  return {begin, end};
}

// Spins until done() or `limit` passed; true when done() held.
template <typename Done>
bool SpinUntil(Done done, std::chrono::microseconds limit) {
  const auto until = std::chrono::steady_clock::now() + limit;
  for (int i = 0;; ++i) {
    if (done()) return true;
    if ((i & 63) == 63) {
      if (std::chrono::steady_clock::now() > until) return false;
      std::this_thread::yield();
    }
  }
}
}  // namespace

void WorkerPool::Run(int n, const std::function<void(int, int)>& fn) {
  if (workers_.empty() || n <= 1) {
    fn(0, n);
    return;
  }
  job_ = &fn;
  job_n_ = n;
  error_ = nullptr;
  pending_.store(static_cast<int>(workers_.size()), std::memory_order_relaxed);
  {
    std::lock_guard lock(mutex_);
    generation_.fetch_add(1, std::memory_order_release);
  }
  start_.notify_all();
  std::exception_ptr own_error;
  try {
    const auto [begin, end] = RangeOf(0, threads(), n);
    fn(begin, end);
  } catch (...) {
    own_error = std::current_exception();
  }
  const auto all_done = [this] { return pending_.load(std::memory_order_acquire) == 0; };
  if (!SpinUntil(all_done, kSpin)) {
    std::unique_lock lock(mutex_);
    finished_.wait(lock, all_done);
  }
  job_ = nullptr;
  if (own_error) std::rethrow_exception(own_error);
  std::lock_guard lock(mutex_);
  if (error_) std::rethrow_exception(error_);
}

void WorkerPool::WorkerLoop(int index) {
  std::uint64_t seen = 0;
  const auto woken = [&] {
    return stop_.load(std::memory_order_acquire) ||
           generation_.load(std::memory_order_acquire) != seen;
  };
  for (;;) {
    if (!SpinUntil(woken, kSpin)) {
      std::unique_lock lock(mutex_);
      start_.wait(lock, woken);
    }
    if (stop_.load()) return;
    seen = generation_.load(std::memory_order_acquire);
    try {
      const auto [begin, end] = RangeOf(index, threads(), job_n_);
      if (begin < end) (*job_)(begin, end);
    } catch (...) {
      std::lock_guard lock(mutex_);
      if (!error_) error_ = std::current_exception();
    }
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      std::lock_guard lock(mutex_);
      finished_.notify_one();
    }
  }
}

// ---- BatchedWorlds --------------------------------------------------------------------------

BatchedWorlds::BatchedWorlds(const EnvOptions& options, int num_envs, int threads,
                             Autoreset autoreset, std::uint64_t seed_stride)
    : options_(options),
      features_(options.feature_size()),
      autoreset_(autoreset),
      seed_stride_(seed_stride),
      worlds_(static_cast<size_t>(std::max(num_envs, 0))),
      pool_(std::clamp(threads, 1, std::max(num_envs, 1))) {
  options_.Validate();
  FIREFLEET_THROW_UNLESS(num_envs >= 1 && num_envs <= 1'000'000,
                         "num_envs must be in [1, 1000000], got ", num_envs);
  FIREFLEET_THROW_UNLESS(threads >= 1, "threads must be >= 1, got ", threads);
  for (Slot& s : worlds_) s.moves.resize(options_.world.agents);
}

void BatchedWorlds::Sense(Slot& slot) { slot.obs = &slot.sim->Sense(options_.interval_memory); }

void BatchedWorlds::StartEpisode(Slot& slot, std::uint64_t seed) {
  slot.sim = std::make_unique<core::Simulation>(options_.world, seed);
  slot.seed = seed;
  slot.done = false;
  ++slot.episodes;
  Sense(slot);
  slot.trace = {};
  if (record_traces_) {
    const core::World& w = slot.sim->world();
    slot.trace.height = options_.world.forest.height;
    slot.trace.width = options_.world.forest.width;
    slot.trace.station = options_.world.station;
    slot.trace.frames.assign(1, w.forest().cells());
    slot.trace.poses.assign(1, {w.poses().begin(), w.poses().end()});
  }
}

void BatchedWorlds::WriteObservations(const Slot& slot, float* out) const {
  const int agents = num_agents();
  for (int k = 0; k < agents; ++k) {
    learning::WriteFeatures(options_.layout, (*slot.obs)[k],
                            std::span<float>(out + static_cast<size_t>(k) * features_, features_));
  }
}

void BatchedWorlds::Reset(std::span<const std::uint64_t> seeds, float* obs) {
  FIREFLEET_THROW_UNLESS(static_cast<int>(seeds.size()) == num_envs(), "reset: ", seeds.size(),
                         " seeds for ", num_envs(), " environments");
  const size_t per_world = static_cast<size_t>(num_agents()) * features_;
  pool_.Run(num_envs(), [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      Slot& s = worlds_[i];
      s.ended_in_last_step = false;
      StartEpisode(s, seeds[i]);
      WriteObservations(s, obs + i * per_world);
    }
  });
}

void BatchedWorlds::CheckActions(std::span<const std::int64_t> actions) const {
  const size_t want = static_cast<size_t>(num_envs()) * num_agents();
  FIREFLEET_THROW_UNLESS(actions.size() == want, "actions: got ", actions.size(),
                         " values, expected ", num_envs(), " x ", num_agents(), " = ", want);
  for (size_t j = 0; j < actions.size(); ++j) {
    const std::int64_t a = actions[j];
    FIREFLEET_THROW_UNLESS(a >= 0 && a < core::kNumMoves, "action ", a, " for agent ",
                           j % num_agents(), " of environment ", j / num_agents(),
                           " is not a move (expected an integer in 0..8)");
  }
  for (int i = 0; i < num_envs(); ++i) {
    FIREFLEET_THROW_UNLESS(worlds_[i].sim != nullptr, "environment ", i,
                           " has not been reset; call reset() first");
    FIREFLEET_THROW_UNLESS(!worlds_[i].done || autoreset_ == Autoreset::kNextStep,
                           "the episode of environment ", i, " has ended; call reset() first");
  }
}

void BatchedWorlds::StepOne(int i, std::span<const std::int64_t> actions, const StepBuffers& out) {
  Slot& s = worlds_[i];
  const int agents = num_agents();
  const size_t per_world = static_cast<size_t>(agents) * features_;
  float* rewards = out.rewards + static_cast<size_t>(i) * agents;
  out.terminated[i] = 0;
  out.truncated[i] = 0;
  if (s.done) {  // kNextStep: the episode ended in the last Step; this one starts the next
    StartEpisode(s, s.seed + seed_stride_);
    s.ended_in_last_step = false;
    std::fill(rewards, rewards + agents, 0.0f);
    WriteObservations(s, out.obs + i * per_world);
    return;
  }
  const std::vector<core::Observation>& obs = *s.obs;
  const core::Forest& forest = s.sim->world().forest();
  for (int k = 0; k < agents; ++k) {
    const core::Observation& o = obs[k];
    const auto a = static_cast<core::Move>(actions[static_cast<size_t>(i) * agents + k]);
    const bool own = o.memory || options_.approach == Approach::kActions;
    s.moves[k] = own ? a : core::ApproachMove(o.p, o.q_fire);
  }
  // The brains keep the moves in the world's frame (--bounds): the reward is the executed move's.
  const std::vector<core::Decision>& decisions = s.sim->Commit(s.moves);
  for (int k = 0; k < agents; ++k) {
    const core::Observation& o = obs[k];
    rewards[k] = o.memory ? static_cast<float>(core::Reward(o, decisions[k].move, forest)) : 0.0f;
  }
  const bool updated = s.sim->Apply({});
  if (record_traces_) {  // as RunEpisode records its trace
    const core::World& w = s.sim->world();
    s.trace.poses.emplace_back(w.poses().begin(), w.poses().end());
    if (updated) s.trace.frames.push_back(w.forest().cells());
  }
  Sense(s);
  s.ended_in_last_step = s.sim->Done();
  if (!s.ended_in_last_step) {
    WriteObservations(s, out.obs + i * per_world);
    return;
  }
  s.result = s.sim->Result();
  s.has_result = true;
  out.terminated[i] = s.result.truncated ? 0 : 1;
  out.truncated[i] = s.result.truncated ? 1 : 0;
  if (autoreset_ == Autoreset::kSameStep) {
    if (out.final_obs) WriteObservations(s, out.final_obs + i * per_world);
    StartEpisode(s, s.seed + seed_stride_);
  } else {
    s.done = true;
  }
  WriteObservations(s, out.obs + i * per_world);
}

void BatchedWorlds::Step(std::span<const std::int64_t> actions, const StepBuffers& out) {
  CheckActions(actions);
  pool_.Run(num_envs(), [&](int begin, int end) {
    for (int i = begin; i < end; ++i) StepOne(i, actions, out);
  });
}

void BatchedWorlds::HeuristicActions(std::int64_t* out) {
  const int agents = num_agents();
  for (int i = 0; i < num_envs(); ++i) {
    FIREFLEET_THROW_UNLESS(worlds_[i].obs != nullptr, "environment ", i,
                           " has not been reset; call reset() first");
  }
  pool_.Run(num_envs(), [&](int begin, int end) {
    for (int i = begin; i < end; ++i) {
      const std::vector<core::Observation>& obs = *worlds_[i].obs;
      for (int k = 0; k < agents; ++k) {
        const core::Observation& o = obs[k];
        const core::Move m = o.memory ? core::HeuristicMove(o) : core::ApproachMove(o.p, o.q_fire);
        out[static_cast<size_t>(i) * agents + k] = core::Index(m);
      }
    }
  });
}

void BatchedWorlds::PolicyActions(std::shared_ptr<const learning::QModel> model,
                                  std::int64_t* out) {
  FIREFLEET_THROW_UNLESS(model != nullptr, "no model");
  FIREFLEET_THROW_UNLESS(
      model->camera_h == options_.world.camera_h && model->camera_w == options_.world.camera_w,
      "the model expects a ", model->camera_h, " x ", model->camera_w,
      " camera, the environment has ", options_.world.camera_h, " x ", options_.world.camera_w);
  learning::MadqnPolicy probe(model);
  FIREFLEET_THROW_UNLESS(!probe.needs_interval_memory() || options_.interval_memory,
                         "the model's action rule '", learning::ActionRuleName(model->action_rule),
                         "' reads the agents' interval memory; create the environment with "
                         "interval_memory=True");
  for (int i = 0; i < num_envs(); ++i) {
    FIREFLEET_THROW_UNLESS(worlds_[i].obs != nullptr, "environment ", i,
                           " has not been reset; call reset() first");
  }
  const int agents = num_agents();
  pool_.Run(num_envs(), [&](int begin, int end) {
    learning::MadqnPolicy policy(model);
    core::MoveChooser chooser;
    std::vector<core::Move> moves;
    for (int i = begin; i < end; ++i) {
      chooser.Choose(*worlds_[i].obs, policy, moves);
      for (int k = 0; k < agents; ++k) {
        out[static_cast<size_t>(i) * agents + k] = core::Index(moves[k]);
      }
    }
  });
}

void BatchedWorlds::HealthyFractions(double* out) const {
  for (int i = 0; i < num_envs(); ++i) {
    out[i] = worlds_[i].sim ? worlds_[i].sim->world().forest().HealthyFraction() : 0.0;
  }
}

void BatchedWorlds::Tanks(std::int32_t* out) const {
  const int agents = num_agents();
  for (int i = 0; i < num_envs(); ++i) {
    for (int k = 0; k < agents; ++k) {
      out[static_cast<size_t>(i) * agents + k] = worlds_[i].obs ? (*worlds_[i].obs)[k].tank : 0;
    }
  }
}

void BatchedWorlds::Memories(std::uint8_t* out) const {
  const int agents = num_agents();
  for (int i = 0; i < num_envs(); ++i) {
    for (int k = 0; k < agents; ++k) {
      out[static_cast<size_t>(i) * agents + k] = worlds_[i].obs && (*worlds_[i].obs)[k].memory;
    }
  }
}

void BatchedWorlds::Positions(std::int32_t* out) const {
  const int agents = num_agents();
  for (int i = 0; i < num_envs(); ++i) {
    if (!worlds_[i].sim) continue;
    const std::span<const core::Vec2i> poses = worlds_[i].sim->world().poses();
    for (int k = 0; k < agents; ++k) {
      out[(static_cast<size_t>(i) * agents + k) * 2] = poses[k].x;
      out[(static_cast<size_t>(i) * agents + k) * 2 + 1] = poses[k].y;
    }
  }
}

void BatchedWorlds::Lattice(int i, std::uint8_t* out) const {
  const std::vector<core::Tree>& cells = world(i).forest().cells();
  for (size_t c = 0; c < cells.size(); ++c) out[c] = static_cast<std::uint8_t>(cells[c]);
}

}  // namespace firefleet::python
