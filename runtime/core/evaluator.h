// Monte Carlo evaluation: N independent episodes (seeds first_seed .. first_seed + N - 1) spread
// over worker threads. Results are stored by episode index, so they do not depend on the
// number of threads.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "runtime/core/policy.h"
#include "runtime/core/simulator.h"
#include "runtime/core/world.h"

namespace firefleet::core {

struct EvalSummary {
  int episodes = 0;
  double loss = 0.0;  // fractions 0..1
  double limited = 0.0;
  double win = 0.0;
  double mean_f = 0.0;
  double mean_t_final = 0.0;
  double wall_s = 0.0;
  std::int64_t agent_steps = 0;     // sum over episodes of tau_final * agents
  std::int64_t model_updates = 0;   // sum of t_final
  std::vector<EpisodeResult> results;  // one per episode, in seed order
};

// Called as episodes finish (from worker threads, serialised): done, total.
using ProgressFn = std::function<void(int done, int total)>;

// threads <= 0 means one per hardware core. `make_policy` may be empty when config.agents == 0.
EvalSummary Evaluate(const WorldConfig& config, const PolicyFactory& make_policy,
                     std::uint64_t first_seed, int episodes, int threads,
                     const ProgressFn& progress = {});

// Fills the fractions and means of `summary` from summary.results.
void Summarise(EvalSummary& summary);

}  // namespace firefleet::core
