// Speed of the simulation core: forest updates, heuristic decisions, whole evaluations.
// Run: build/bin/core_bench [--benchmark_repetitions=5 --benchmark_report_aggregates_only=true]
#include <benchmark/benchmark.h>

#include <memory>

#include "runtime/core/evaluator.h"
#include "runtime/core/learning/policy_factory.h"
#include "runtime/core/simulator.h"

namespace firefleet::core {
namespace {

// Fixed work that no simulation change touches: 2^20 uniform draws summed. The speed guard
// (core_speed_guard.py) divides the uncontrolled episode by it, so a slower forest is seen too.
void BM_RngReference(benchmark::State& state) {
  Rng rng(1);
  for (auto _ : state) {
    double sum = 0.0;
    for (int i = 0; i < (1 << 20); ++i) sum += rng.UniformDouble();
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_RngReference)->Unit(benchmark::kMicrosecond);

// Uncontrolled episodes of `config` (agents 0), seeds 0, 1, ...; reports lattice cells
// advanced/s.
void RunUncontrolled(benchmark::State& state, const WorldConfig& config) {
  std::uint64_t seed = 0;
  std::int64_t updates = 0;
  for (auto _ : state) {
    const EpisodeResult r = RunEpisode(config, seed++, nullptr);
    updates += r.t_final;
    benchmark::DoNotOptimize(r.f);
  }
  state.counters["cell_updates_per_s"] = benchmark::Counter(
      static_cast<double>(updates) * config.forest.height * config.forest.width,
      benchmark::Counter::kIsRate);
}

// One uncontrolled 50 x 50 episode (about 140 model updates).
void BM_UncontrolledEpisode(benchmark::State& state) {
  WorldConfig config;
  config.agents = 0;
  RunUncontrolled(state, config);
}
BENCHMARK(BM_UncontrolledEpisode)->Unit(benchmark::kMicrosecond);

// An uncontrolled 50 x 50 episode with wind (5 m/s to 30 degrees) and a 10-degree tilt towards
// +x: the direction-dependent path of Forest::Update (UpdateImpl<false, true>), for comparison
// with BM_UncontrolledEpisode. Builds the per-side table each episode, as every World does.
void BM_UncontrolledEpisodeWindSlope(benchmark::State& state) {
  WorldConfig config;
  config.agents = 0;
  config.forest.wind_speed = 5.0;
  config.forest.wind_direction = 30.0;
  std::vector<double> elevation;
  for (int r = 0; r < 50; ++r) {
    for (int c = 0; c < 50; ++c) elevation.push_back(1.763 * c);  // 10 m cells: 10 degrees
  }
  config.forest.terrain = std::make_shared<const Terrain>(50, 50, std::move(elevation), 10.0);
  RunUncontrolled(state, config);
}
BENCHMARK(BM_UncontrolledEpisodeWindSlope)->Unit(benchmark::kMicrosecond);

// One episode of the full-information reference "central" with C agents on one thread.
void BM_CentralEpisode(benchmark::State& state) {
  WorldConfig config;
  config.agents = static_cast<int>(state.range(0));
  const std::unique_ptr<Policy> policy = MakePolicyFactory("central")();
  std::uint64_t seed = 0;
  for (auto _ : state) {
    const EpisodeResult r = RunEpisode(config, seed++, policy.get());
    benchmark::DoNotOptimize(r.f);
  }
}
BENCHMARK(BM_CentralEpisode)->Arg(10)->Arg(100)->Unit(benchmark::kMillisecond);

// One heuristic episode with C agents on one thread; reports agent steps/s.
void BM_HeuristicEpisode(benchmark::State& state) {
  WorldConfig config;
  config.agents = static_cast<int>(state.range(0));
  HeuristicPolicy policy;
  std::uint64_t seed = 0;
  std::int64_t steps = 0;
  for (auto _ : state) {
    const EpisodeResult r = RunEpisode(config, seed++, &policy);
    steps += r.tau_final * config.agents;
    benchmark::DoNotOptimize(r.f);
  }
  state.counters["agent_steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_HeuristicEpisode)->Arg(10)->Arg(50)->Arg(100)->Unit(benchmark::kMillisecond);

// One episode of the shipped MADQN model (beacon-economy: the interval memory of heard beacons is
// on) with C agents on one thread; reports agent steps/s.
void BM_MadqnEpisode(benchmark::State& state) {
  WorldConfig config;
  config.agents = static_cast<int>(state.range(0));
  const std::unique_ptr<Policy> policy = MakePolicyFactory("madqn")();
  std::uint64_t seed = 0;
  std::int64_t steps = 0;
  for (auto _ : state) {
    const EpisodeResult r = RunEpisode(config, seed++, policy.get());
    steps += r.tau_final * config.agents;
    benchmark::DoNotOptimize(r.f);
  }
  state.counters["agent_steps_per_s"] =
      benchmark::Counter(static_cast<double>(steps), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MadqnEpisode)->Arg(10)->Arg(50)->Unit(benchmark::kMillisecond);

// The issue-2 target: 1,000 heuristic episodes, 10 agents, 50 x 50, on both cores.
void BM_Eval1000Heuristic10Agents(benchmark::State& state) {
  WorldConfig config;
  config.agents = 10;
  const PolicyFactory factory = MakePolicyFactory("heuristic");
  for (auto _ : state) {
    const EvalSummary s = Evaluate(config, factory, 0, 1000, 2);
    benchmark::DoNotOptimize(s.mean_f);
  }
}
BENCHMARK(BM_Eval1000Heuristic10Agents)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

// One heuristic decision from a fixed observation.
void BM_HeuristicMove(benchmark::State& state) {
  Observation obs;
  obs.id = 3;
  obs.p = {30, 31};
  obs.q_fire = {25.5, 25.5};
  obs.nearest = Beacon{1, {29, 33}};
  obs.memory = true;
  for (auto _ : state) {
    benchmark::DoNotOptimize(HeuristicMove(obs));
  }
}
BENCHMARK(BM_HeuristicMove);

}  // namespace
}  // namespace firefleet::core

BENCHMARK_MAIN();
