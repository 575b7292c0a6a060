// Multi-agent DQN training (SPEC §3): one Q-network shared by every agent, trained centrally from
// the transitions of all agents with c = true, executed greedily and decentrally.
//
// Reads like CleanRL's dqn.py: the hyper-parameters are one struct (TrainConfig, printed by
// Describe()), the loop in dqn_trainer.cc runs prefill -> act (epsilon = "ask the heuristic")
// -> store -> one gradient step per agent step -> target sync every N updates, and every random
// draw comes from generators seeded by TrainConfig::seed.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "runtime/core/bounds.h"
#include "runtime/core/brain.h"
#include "runtime/core/learning/features.h"
#include "runtime/core/learning/model_file.h"
#include "runtime/core/world.h"

namespace firefleet::learning {

// One evaluation setting for checkpoint selection (held-out seeds, greedy policy).
struct ValidationCell {
  int agents = 10;
  int fires = 4;
  int capacity = 0;  // 0 = unlimited
  core::RefillMode refill = core::RefillMode::kStation;
  double p_spread = 0.2763;
  double beta = 0.9048;
  double target_win = 0.0;  // the win fraction to beat (the paper's MADQN number)
};

struct TrainConfig {
  std::string algo = "madqn-paper";  // label stored in the model notes

  // ---- environment (training episodes) ----
  int forest = 50;                       // side of the square lattice
  int t_limit = 100;                     // model updates per training episode
  int u_limit = 6;                       // agent steps per model update (training and validation)
  core::StartMode start_mode = core::StartMode::kReference;  // agent starts (ditto)
  core::Bounds bounds = core::Bounds::kNone;  // where agents may go (ditto; world --bounds)
  std::vector<int> team_sizes = {10};    // each episode draws its team size uniformly from these
  std::vector<int> fire_sizes = {4};     // ... and its F x F initial fire from these
  std::vector<int> capacities = {0};     // ... and its tank capacity d (0 = unlimited)
  core::RefillMode limited_refill = core::RefillMode::kLegacy;  // refill of limited episodes
  // Domain randomisation over issue 25's worlds; each list is drawn from (uniformly, per episode)
  // only when it is not its default, so configurations without them replay their random streams
  // (and write their models) byte for byte as before.
  std::vector<double> wind_speeds = {0.0};  // ... and its wind speed V in m/s
  bool random_wind_direction = false;       // ... and (when V > 0) a direction uniform in [0, 360)
  std::vector<int> ignitions = {1};         // ... and its number of F x F ignition blocks

  // ---- network ----
  FeatureLayout layout = FeatureLayout::kPaper;
  std::vector<int> hidden = {2048, 2048};  // hidden widths (the reference code: 2 x 2048)
  // How greedy moves are chosen from the Q-values: action_rule in validation and in the model
  // written (so at run time), train_action_rule for the greedy moves of training episodes.
  ActionRule action_rule = ActionRule::kArgmax;
  ActionRule train_action_rule = ActionRule::kArgmax;

  // ---- DQN ----
  int episodes = 110;                  // training episodes per run
  int runs = 1;                        // independent runs (seeds seed, seed+1, ...); best kept
  std::uint64_t seed = 0;
  std::int64_t replay_capacity = 1'000'000;
  int prefill = 5000;                  // heuristic transitions stored before learning starts
  int batch = 32;
  float learning_rate = 1e-4f;
  float adam_epsilon = 1e-8f;
  float gamma = 0.95f;
  int target_sync = 6000;              // updates between target-network copies
  double epsilon_start = 1.0;          // P(ask the heuristic) ...
  double epsilon_end = 0.15;
  int epsilon_updates = 20000;         // ... annealed linearly over this many updates
  // Of the exploring draws, this fraction takes a uniformly random move instead of asking the
  // heuristic (SPEC §3 explores with the heuristic only: 0), so moves the heuristic never takes
  // get Q-targets too.
  double random_explore = 0.0;
  bool huber = false;                  // Huber (delta 1) instead of squared TD error
  bool double_dqn = false;             // online argmax, target evaluation
  int n_step = 1;                      // n-step returns
  int updates_per_step = 1;            // gradient updates per agent step
  // Training-only reward change (centralised training may use the true world state): a move onto
  // a burning tree that already received retardant in this model-update interval (so the drop is
  // wasted) earns -wasted_drop_penalty instead of SPEC §3's burning-tree term. 0 = SPEC reward.
  double wasted_drop_penalty = 0.0;
  // The same term only for agents whose tank is finite (limited-capacity episodes), so a policy
  // that sees its tank (layout extended-tank) can learn economy there and keep unlimited play.
  double limited_wasted_drop_penalty = 0.0;
  // When an agent leaves the fire because its tank ran empty (memory c reset), its pending
  // transitions end with discount 0 (no more reward: the return of an empty legacy tank is 0)
  // instead of bootstrapping from the station state the network never trains on.
  bool terminal_on_empty = false;
  // Training-only team term (centralised training may read the world): at every model update,
  // each agent that acted with c = true in the step before it earns -ignition_penalty times the
  // number of trees that caught fire in that update (the episode's f is 1 - all ignitions / H*W,
  // so the team term is the outcome itself). 0 = SPEC reward.
  double ignition_penalty = 0.0;

  // ---- checkpoint selection on held-out validation seeds ----
  int validate_every = 0;              // episodes between validations; 0 = keep the final network
  int validate_after = 0;              // first episode (1-based) that may be validated
  int validation_episodes = 100;       // per cell
  std::uint64_t validation_seed = 1'000'000'000;  // disjoint from evaluation seeds 0..
  std::vector<ValidationCell> validation_cells;
  int final_candidates = 4;            // best screened networks re-evaluated at the end
  int final_validation_episodes = 300; // per cell, on fresh seeds; 0 = trust the screening
  // A cell's margin above its target counts at most this much in SelectionScore, so cells far
  // above their targets do not outvote a cell that is close to its own (1 = no cap in effect).
  double selection_margin_cap = 1.0;
  // Worker threads (0 = one per hardware core): the independent runs train in parallel, each
  // validating on its share of the threads, and the final re-evaluation uses them all. Not a
  // hyper-parameter: the model (and Describe) is the same byte for byte whatever the count.
  int threads = 0;

  // The faithful SPEC §3 configuration ("madqn-paper").
  static TrainConfig Paper();
  // firefleet's learner ("madqn-plus"): Double DQN, Huber, n-step, extended features, a mix of
  // team and fire sizes, several runs and checkpoint selection on validation seeds.
  static TrainConfig Plus();
  // The hardware configuration (the paper's Robotarium demo): madqn-plus's learner on a 10 x 10
  // forest, 4 agents, u_limit 2, uniform starts, 1 x 1 to 3 x 3 fires ("madqn-robotarium").
  static TrainConfig Robotarium();
  // Throws firefleet::Error naming the first bad value.
  void Validate() const;
};

// Multi-line "name = value" dump of every hyper-parameter (printed at start, stored in models).
std::string Describe(const TrainConfig& config);

// Reported after every training episode.
struct EpisodeStats {
  int run = 0;                 // 0-based
  int episode = 0;             // 1-based within the run
  int agents = 0;
  int fires = 0;
  double reward = 0.0;         // sum of rewards of all transitions of the episode
  double mean_loss = 0.0;      // mean TD loss of the episode's updates
  double epsilon = 0.0;        // at the end of the episode
  double f = 0.0;              // healthy fraction at the end (t_limit cap)
  std::int64_t updates = 0;    // gradient updates so far in this run
  double updates_per_s = 0.0;  // over this episode
  bool validated = false;
  double validation_score = 0.0;               // SelectionScore of validation_wins
  std::vector<double> validation_wins;         // per validation cell
  bool new_best = false;
};

struct TrainResult {
  int episodes = 0;               // training episodes over all runs
  std::int64_t updates = 0;       // gradient updates over all runs
  double wall_s = 0.0;            // including time before a resume
  bool selected = false;          // true when the model was chosen by validation
  double best_score = 0.0;
  int best_run = 0;
  int best_episode = 0;
  QModel model;                   // the network to ship
};

struct TrainHooks {
  std::function<void(const EpisodeStats&)> on_episode;  // progress (may be empty)
  std::string checkpoint_path;    // empty = no checkpoints
  int checkpoint_every = 10;      // episodes
  bool resume = false;            // continue from checkpoint_path if it exists
  // Final selection: run, episode, screening score, final score, final per-cell wins.
  std::function<void(int, int, double, double, const std::vector<double>&)> on_candidate;
};

// The selection score of per-validation-cell win fractions (wins[i] for validation_cells[i]).
double SelectionScore(const TrainConfig& config, const std::vector<double>& wins);

// Runs config.runs independent trainings (in parallel on config.threads threads) and returns the
// selected (or the last run's final) network, the same for any thread count.
// With validation on, every validate_every episodes the greedy network plays
// validation_episodes held-out episodes per validation cell; the final_candidates best by
// SelectionScore are re-evaluated on final_validation_episodes fresh seeds per cell and the best
// of those is returned. Score = mean(min(win - target, selection_margin_cap)) -
// mean(max(0, target - win)).
TrainResult Train(const TrainConfig& config, const TrainHooks& hooks = {});

}  // namespace firefleet::learning
