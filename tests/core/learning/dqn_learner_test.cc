// DQN updates: the TD loss, learning a 2-state MDP exactly, determinism, and no allocation.
#include "runtime/core/learning/dqn_learner.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "runtime/core/learning/float_env.h"

// Counts heap allocations made while g_count_allocations is true (whole test binary).
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_count_allocations.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace firefleet::learning {
namespace {

TEST(TdLoss, SquaredAndHuberValuesAndGradients) {
  MatrixXf q = MatrixXf::Zero(3, 2);
  q(1, 0) = 3.0f;   // sample 0 took action 1: error 3 - 1 = 2
  q(2, 1) = -0.5f;  // sample 1 took action 2: error -0.5 - 0 = -0.5
  const std::vector<int> a = {1, 2};
  const std::vector<float> y = {1.0f, 0.0f};
  MatrixXf d(3, 2);
  EXPECT_NEAR(TdLoss(q, a, y, false, d), (4.0 + 0.25) / 2, 1e-6);
  EXPECT_FLOAT_EQ(d(1, 0), 2.0f * 2.0f / 2);
  EXPECT_FLOAT_EQ(d(2, 1), 2.0f * -0.5f / 2);
  EXPECT_EQ(d(0, 0), 0.0f);
  EXPECT_NEAR(TdLoss(q, a, y, true, d), ((2.0 - 0.5) + 0.5 * 0.25) / 2, 1e-6);
  EXPECT_FLOAT_EQ(d(1, 0), 1.0f / 2);  // clipped
  EXPECT_FLOAT_EQ(d(2, 1), -0.5f / 2);
}

// The 2-state, 2-action MDP of these tests (gamma = 0.9), states one-hot:
//   s0: a0 -> r 0,   s1      a1 -> r 0.2, s0
//   s1: a0 -> r 1,   s0      a1 -> r 0,   s1
// Value iteration gives Q*; the optimal policy takes a0 in both states.
constexpr float kGamma = 0.9f;
struct Step {
  int s, a;
  float r;
  int next;
};
constexpr Step kSteps[] = {{0, 0, 0.0f, 1}, {0, 1, 0.2f, 0}, {1, 0, 1.0f, 0}, {1, 1, 0.0f, 1}};

std::array<std::array<double, 2>, 2> OptimalQ() {
  std::array<std::array<double, 2>, 2> q{};
  for (int it = 0; it < 2000; ++it) {
    auto next = q;
    for (const Step& s : kSteps) {
      next[s.s][s.a] = s.r + kGamma * std::max(q[s.next][0], q[s.next][1]);
    }
    q = next;
  }
  return q;
}

LearnerOptions ToyOptions(bool double_dqn) {
  LearnerOptions o;
  o.sizes = {2, 32, 2};
  o.replay_capacity = 1000;
  o.batch = 32;
  o.adam.learning_rate = 3e-3f;
  o.target_sync = 100;
  o.huber = false;
  o.double_dqn = double_dqn;
  return o;
}

void FillToy(DqnLearner& learner) {
  for (int copy = 0; copy < 50; ++copy) {
    for (const Step& s : kSteps) {
      std::vector<float> x(2, 0.0f), n(2, 0.0f);
      x[s.s] = 1.0f;
      n[s.next] = 1.0f;
      learner.replay().Add(x, s.a, s.r, n, kGamma);
    }
  }
}

std::array<float, 2> QOf(DqnLearner& learner, int state) {
  MlpWorkspace ws(learner.online(), 1);
  ws.input(1).setZero();
  ws.input(1)(state, 0) = 1.0f;
  learner.online().Forward(1, ws);
  return {ws.output(1)(0, 0), ws.output(1)(1, 0)};
}

class ToyMdp : public ::testing::TestWithParam<bool> {};

// Fitted Q-iteration through Update() converges to Q* within 0.1 (|Q*| ~ 5) in 6000 updates,
// for vanilla and Double DQN targets.
TEST_P(ToyMdp, LearnsTheOptimalQValues) {
  core::Rng init(11), rng(12);
  DqnLearner learner(ToyOptions(GetParam()), init);
  FillToy(learner);
  ScopedFlushDenormals ftz;
  for (int u = 0; u < 6000; ++u) learner.Update(rng);
  const auto q_star = OptimalQ();
  for (int s = 0; s < 2; ++s) {
    const auto q = QOf(learner, s);
    for (int a = 0; a < 2; ++a) EXPECT_NEAR(q[a], q_star[s][a], 0.1) << "s" << s << " a" << a;
    EXPECT_GT(q[0], q[1]) << "greedy action in s" << s;
  }
}
INSTANTIATE_TEST_SUITE_P(VanillaAndDouble, ToyMdp, ::testing::Values(false, true));

TEST(DqnLearner, FixedSeedGivesIdenticalParameters) {
  auto train = [](std::uint64_t seed) {
    core::Rng init(seed), rng(seed + 1);
    DqnLearner learner(ToyOptions(true), init);
    FillToy(learner);
    for (int u = 0; u < 300; ++u) learner.Update(rng);
    const std::span<const float> p = learner.online().params();
    return std::vector<float>(p.begin(), p.end());
  };
  EXPECT_EQ(train(5), train(5));
  EXPECT_NE(train(5), train(6));
}

TEST(DqnLearner, TargetSyncsEveryNUpdates) {
  core::Rng init(1), rng(2);
  LearnerOptions o = ToyOptions(false);
  o.target_sync = 10;
  DqnLearner learner(o, init);
  FillToy(learner);
  auto same = [&] {
    return std::equal(learner.online().params().begin(), learner.online().params().end(),
                      learner.target().params().begin());
  };
  EXPECT_TRUE(same());
  for (int u = 0; u < 9; ++u) learner.Update(rng);
  EXPECT_FALSE(same());
  learner.Update(rng);
  EXPECT_TRUE(same());
}

TEST(DqnLearner, UpdateDoesNotAllocate) {
  core::Rng init(1), rng(2);
  LearnerOptions o = ToyOptions(true);
  o.sizes = {14, 64, 64, 9};
  DqnLearner learner(o, init);
  std::vector<float> x(14, 0.5f);
  for (int k = 0; k < 100; ++k) learner.replay().Add(x, k % 9, 1.0f, x, kGamma);
  learner.Update(rng);  // warm-up
  g_allocations = 0;
  g_count_allocations = true;
  for (int u = 0; u < 50; ++u) learner.Update(rng);
  g_count_allocations = false;
  EXPECT_EQ(g_allocations.load(), 0);
}

}  // namespace
}  // namespace firefleet::learning
