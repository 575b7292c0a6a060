// N independent in-process episodes stepped together from flat arrays: the engine under the
// Python module's ParallelEnv (N = 1) and VecEnv. Nothing here knows about Python; the bindings
// (module.cc) hand it numpy buffers and release the GIL around Step and Reset.
//
// Each world is a core::Simulation stepped exactly as core::RunEpisode steps it (Sense, choose,
// Act), so a rollout that plays the heuristic's moves ends with RunEpisode's forest digest.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <thread>
#include <vector>

#include "runtime/core/learning/features.h"
#include "runtime/core/learning/model_file.h"
#include "runtime/core/simulator.h"
#include "runtime/core/world.h"

namespace firefleet::python {

// Who moves the agents whose memory c is still false (they have not reached the fire yet).
enum class Approach {
  kRule,     // SPEC §3's approach rule; the caller's action for such an agent is ignored
  kActions,  // the caller's action, like any other agent's
};

// What Step does with a world whose episode has ended (Gymnasium's autoreset modes).
enum class Autoreset {
  kDisabled,  // the world stays ended; Step throws until Reset
  kSameStep,  // the next episode starts within the Step that ended the last (final_obs has it)
  kNextStep,  // the ending Step returns the last observation; the next Step starts the next
              // episode (ignoring that world's actions: reward 0, not ended)
};

struct EnvOptions {
  core::WorldConfig world;
  learning::FeatureLayout layout = learning::FeatureLayout::kPaper;
  Approach approach = Approach::kRule;
  // Keep every agent's interval memory of heard beacons (AgentBrain::Sense(obs, heard)); only
  // MADQN action rules that read Observation::treated need it. O(agents) per agent and step.
  bool interval_memory = false;

  // Throws firefleet::Error naming the first bad value.
  void Validate() const;
  int feature_size() const { return learning::FeatureSize(layout, world.camera_h, world.camera_w); }
};

// A fixed set of worker threads that runs one function over index ranges; the calling thread
// takes the first range. Exceptions from any range are rethrown by Run. Between jobs the
// workers spin for up to kSpin before they sleep on a condition variable, and so does the
// caller while it waits for them: a VecEnv step is ~100 us of work, about what a futex wake-up
// costs on a busy machine.
class WorkerPool {
 public:
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }
  // Calls fn(begin, end) on contiguous ranges that cover [0, n), one range per thread.
  void Run(int n, const std::function<void(int, int)>& fn);

  static constexpr std::chrono::microseconds kSpin{200};

 private:
  void WorkerLoop(int index);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_;
  std::condition_variable finished_;
  const std::function<void(int, int)>* job_ = nullptr;  // written before generation_ moves
  int job_n_ = 0;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> pending_{0};
  std::atomic<bool> stop_{false};
  std::exception_ptr error_;  // guarded by mutex_
};

// Output buffers of one Step. Shapes: obs and final_obs N x agents x features (float32),
// rewards N x agents (float32), terminated and truncated N (bytes 0/1). final_obs may be null;
// when given, the last observation of every episode that ended in this step goes there.
struct StepBuffers {
  float* obs = nullptr;
  float* rewards = nullptr;
  std::uint8_t* terminated = nullptr;
  std::uint8_t* truncated = nullptr;
  float* final_obs = nullptr;
};

class BatchedWorlds {
 public:
  // `autoreset`: when a world whose episode ended starts its next (see Autoreset), with seed =
  // its previous seed + seed_stride.
  BatchedWorlds(const EnvOptions& options, int num_envs, int threads, Autoreset autoreset,
                std::uint64_t seed_stride);

  const EnvOptions& options() const { return options_; }
  int num_envs() const { return static_cast<int>(worlds_.size()); }
  int num_agents() const { return options_.world.agents; }
  int feature_size() const { return features_; }
  int threads() const { return pool_.threads(); }

  // Starts a new episode in every world, world i with seeds[i] (seeds.size() == num_envs());
  // writes the first observations into obs (N x agents x features).
  void Reset(std::span<const std::uint64_t> seeds, float* obs);

  // Throws firefleet::Error naming the first bad entry: actions.size() != N * agents, a move
  // outside 0..8, or (autoreset disabled) a world whose episode has ended. Nothing changes then.
  void CheckActions(std::span<const std::int64_t> actions) const;
  // One agent step in every world (CheckActions first). actions[i * agents + k] is agent k's move
  // in world i, numbered as core::Move. Rewards are SPEC §3's for agents with c = true (0 for
  // the others), read before the move.
  void Step(std::span<const std::int64_t> actions, const StepBuffers& out);

  // Moves of a policy for every agent's current observation (N x agents): the approach rule
  // while c is false, the policy once c is true (core::MoveChooser, as RunEpisode chooses).
  void HeuristicActions(std::int64_t* out);
  void PolicyActions(std::shared_ptr<const learning::QModel> model, std::int64_t* out);

  // Per-world state, for infos. Shapes N (f, t, tau, episodes, done), N x agents (tank, memory),
  // N x agents x 2 (positions, agent frame).
  void HealthyFractions(double* out) const;
  void Tanks(std::int32_t* out) const;
  void Memories(std::uint8_t* out) const;
  void Positions(std::int32_t* out) const;
  // The lattice of world i (H x W codes 0..2, row-major).
  void Lattice(int i, std::uint8_t* out) const;
  const core::World& world(int i) const { return worlds_[i].sim->world(); }
  std::uint64_t seed(int i) const { return worlds_[i].seed; }
  bool done(int i) const { return worlds_[i].done; }
  int episodes(int i) const { return worlds_[i].episodes; }
  // The result of world i's last finished episode (valid when has_result(i)).
  bool has_result(int i) const { return worlds_[i].has_result; }
  const core::EpisodeResult& result(int i) const { return worlds_[i].result; }
  // Keep every world's core::EpisodeTrace (the lattice at each model update, the poses at each
  // step) from the next episode on, as RunEpisode's trace: what a picture of the episode needs.
  void set_record_traces(bool on) { record_traces_ = on; }
  bool record_traces() const { return record_traces_; }
  // World i's episode so far (empty unless record_traces() was on when it started).
  const core::EpisodeTrace& trace(int i) const { return worlds_[i].trace; }
  // Whether world i's episode ended in the last Step (auto-reset or not).
  bool ended_in_last_step(int i) const { return worlds_[i].ended_in_last_step; }

 private:
  struct Slot {
    std::unique_ptr<core::Simulation> sim;
    const std::vector<core::Observation>* obs = nullptr;  // the last Sense()
    std::uint64_t seed = 0;
    int episodes = 0;
    bool done = false;
    bool ended_in_last_step = false;
    bool has_result = false;
    core::EpisodeResult result;
    std::vector<core::Move> moves;
    core::MoveChooser chooser;
    core::EpisodeTrace trace;  // kept when record_traces_
  };

  void StartEpisode(Slot& slot, std::uint64_t seed);
  void Sense(Slot& slot);
  void WriteObservations(const Slot& slot, float* out) const;
  void StepOne(int i, std::span<const std::int64_t> actions, const StepBuffers& out);

  EnvOptions options_;
  int features_;
  Autoreset autoreset_;
  std::uint64_t seed_stride_;
  bool record_traces_ = false;
  std::vector<Slot> worlds_;
  WorkerPool pool_;
};

}  // namespace firefleet::python
