#include "runtime/core/evaluator.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <mutex>
#include <thread>

#include "runtime/core/check.h"

namespace firefleet::core {

void Summarise(EvalSummary& s) {
  s.episodes = static_cast<int>(s.results.size());
  int loss = 0;
  int limited = 0;
  int win = 0;
  double sum_f = 0.0;
  double sum_t = 0.0;
  s.agent_steps = 0;
  s.model_updates = 0;
  for (const EpisodeResult& r : s.results) {
    switch (Classify(r.f)) {
      case Outcome::kLoss: ++loss; break;
      case Outcome::kLimited: ++limited; break;
      case Outcome::kWin: ++win; break;
    }
    sum_f += r.f;
    sum_t += r.t_final;
    s.model_updates += r.t_final;
  }
  const double n = std::max(1, s.episodes);
  s.loss = loss / n;
  s.limited = limited / n;
  s.win = win / n;
  s.mean_f = sum_f / n;
  s.mean_t_final = sum_t / n;
}

EvalSummary Evaluate(const WorldConfig& config, const PolicyFactory& make_policy,
                     std::uint64_t first_seed, int episodes, int threads,
                     const ProgressFn& progress) {
  config.Validate();
  FIREFLEET_THROW_UNLESS(episodes >= 1, "--episodes must be >= 1, got ", episodes);
  FIREFLEET_THROW_UNLESS(config.agents == 0 || static_cast<bool>(make_policy),
                         "evaluation with agents needs a policy");
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min(threads, episodes);

  EvalSummary summary;
  summary.results.resize(episodes);
  std::atomic<int> next{0};
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  std::exception_ptr failure;
  std::mutex failure_mutex;

  const auto start = std::chrono::steady_clock::now();
  auto worker = [&]() {
    try {
      std::unique_ptr<Policy> policy;
      if (config.agents > 0) policy = make_policy();
      for (int i = next.fetch_add(1); i < episodes; i = next.fetch_add(1)) {
        summary.results[i] = RunEpisode(config, first_seed + i, policy.get());
        const int d = done.fetch_add(1) + 1;
        if (progress) {
          std::lock_guard lock(progress_mutex);
          progress(d, episodes);
        }
      }
    } catch (...) {
      std::lock_guard lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next.store(episodes);  // stop the others
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);

  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  Summarise(summary);
  for (const EpisodeResult& r : summary.results) summary.agent_steps += r.tau_final * config.agents;
  return summary;
}

}  // namespace firefleet::core
