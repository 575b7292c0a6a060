// Throughput of the Q-network: batched inference (queries/s), DQN updates (updates/s) and the
// MadqnPolicy on real observations, each with its arithmetic rate (counter GFLOP/s, 2 FLOPs per
// multiply-add of the weight products). Run: build-nn/bin/learning_bench.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "runtime/core/learning/dqn_learner.h"
#include "runtime/core/learning/features.h"
#include "runtime/core/learning/float_env.h"
#include "runtime/core/learning/madqn_policy.h"
#include "runtime/core/simulator.h"

namespace firefleet::learning {
namespace {

std::vector<int> Sizes(int inputs, int width, int depth) {
  std::vector<int> s = {inputs};
  for (int i = 0; i < depth; ++i) s.push_back(width);
  s.push_back(9);
  return s;
}

// Args: width, depth, batch.
void BM_MlpForward(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  const int depth = static_cast<int>(state.range(1));
  const int batch = static_cast<int>(state.range(2));
  Mlp net(Sizes(35, width, depth));
  core::Rng rng(1);
  net.Initialize(rng);
  MlpWorkspace ws(net, batch);
  ws.input(batch).setConstant(0.5f);
  ScopedFlushDenormals ftz;
  for (auto _ : state) {
    net.Forward(batch, ws);
    benchmark::DoNotOptimize(ws.output(batch).data());
  }
  const double queries = static_cast<double>(state.iterations()) * batch;
  state.counters["queries/s"] = benchmark::Counter(queries, benchmark::Counter::kIsRate);
  state.counters["GFLOP/s"] = benchmark::Counter(
      queries * 2.0 * net.MultiplyAddsPerSample() * 1e-9, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MlpForward)
    ->Args({64, 2, 1})->Args({64, 2, 10})->Args({64, 2, 50})->Args({64, 2, 100})
    ->Args({256, 2, 32})->Args({256, 2, 100})->Args({2048, 2, 32})->Args({2048, 2, 100});

// One DQN update (sample 32, target + Double-DQN forward passes, loss, backward, Adam).
// FLOPs counted: 3 forward passes + backward (weight and input gradients) = 5 x forward.
void BM_DqnUpdate(benchmark::State& state) {
  const int width = static_cast<int>(state.range(0));
  LearnerOptions o;
  o.sizes = Sizes(35, width, 2);
  o.replay_capacity = 100000;
  o.batch = 32;
  o.double_dqn = true;
  o.huber = true;
  core::Rng init(1), rng(2);
  DqnLearner learner(o, init);
  std::vector<float> x(35);
  for (int k = 0; k < 50000; ++k) {
    for (float& v : x) v = static_cast<float>(rng.UniformDouble());
    learner.replay().Add(x, k % 9, 1.0f, x, 0.95f);
  }
  ScopedFlushDenormals ftz;
  for (auto _ : state) benchmark::DoNotOptimize(learner.Update(rng));
  const double updates = static_cast<double>(state.iterations());
  state.counters["updates/s"] = benchmark::Counter(updates, benchmark::Counter::kIsRate);
  state.counters["GFLOP/s"] = benchmark::Counter(
      updates * 5.0 * 2.0 * learner.online().MultiplyAddsPerSample() * o.batch * 1e-9,
      benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DqnUpdate)->Arg(64)->Arg(256)->Arg(2048);

// MadqnPolicy::Act on the observations of a real step (features + forward + move choice).
// Args: agents, action rule (0 = argmax, 1 = tank-economy with capacity-10 tanks, the shipped
// model's rule in the limited cells).
void BM_MadqnPolicyAct(benchmark::State& state) {
  const int agents = static_cast<int>(state.range(0));
  const bool economy = state.range(1) != 0;
  auto model = std::make_shared<QModel>();
  model->layout = FeatureLayout::kExtended;
  model->action_rule = economy ? ActionRule::kTankEconomy : ActionRule::kArgmax;
  model->net = Mlp(Sizes(35, 64, 2));
  core::Rng rng(3);
  model->net.Initialize(rng);
  MadqnPolicy policy(model);
  core::WorldConfig wc;
  wc.agents = agents;
  wc.fires = 10;
  if (economy) {
    wc.capacity = 10;
    wc.refill = core::RefillMode::kLegacy;
  }
  core::Simulation sim(wc, 1);
  core::HeuristicPolicy heuristic;
  core::MoveChooser chooser;
  std::vector<core::Move> moves;
  for (int step = 0; step < 40; ++step) {  // a mid-episode step: agents at the fire
    chooser.Choose(sim.Sense(), heuristic, moves);
    sim.Act(moves);
  }
  const std::vector<core::Observation> obs = sim.Sense();
  std::vector<core::Move> out(obs.size());
  for (auto _ : state) {
    policy.Act(obs, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["queries/s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * agents, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_MadqnPolicyAct)
    ->Args({10, 0})->Args({50, 0})->Args({100, 0})->Args({10, 1})->Args({50, 1})->Args({100, 1});

}  // namespace
}  // namespace firefleet::learning

BENCHMARK_MAIN();
