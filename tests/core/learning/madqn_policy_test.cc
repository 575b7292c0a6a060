// The MADQN policy: batched answers equal one-by-one answers, features, the factory, the
// shipped model.
#include "runtime/core/learning/madqn_policy.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "runtime/core/check.h"
#include "runtime/core/learning/float_env.h"
#include "runtime/core/learning/policy_factory.h"
#include "runtime/core/simulator.h"

namespace firefleet::learning {
namespace {

std::shared_ptr<const QModel> RandomModel(FeatureLayout layout, std::uint64_t seed) {
  auto m = std::make_shared<QModel>();
  m->layout = layout;
  m->net = Mlp({FeatureSize(layout, 3, 3), 16, 16, 9});
  core::Rng rng(seed);
  m->net.Initialize(rng);
  return m;
}

// Observations of a real mid-episode step (50 agents around a 10 x 10 fire).
std::vector<core::Observation> SomeObservations() {
  core::WorldConfig wc;
  wc.agents = 50;
  wc.fires = 10;
  core::Simulation sim(wc, 9);
  core::HeuristicPolicy h;
  core::MoveChooser chooser;
  std::vector<core::Move> moves;
  for (int step = 0; step < 60; ++step) {
    chooser.Choose(sim.Sense(), h, moves);
    sim.Act(moves);
  }
  return sim.Sense();
}

TEST(MadqnPolicy, BatchedActEqualsOneAtATime) {
  for (const FeatureLayout layout : {FeatureLayout::kPaper, FeatureLayout::kExtended}) {
    MadqnPolicy policy(RandomModel(layout, 4));
    const std::vector<core::Observation> obs = SomeObservations();
    std::vector<core::Move> batched(obs.size());
    policy.Act(obs, batched);
    const MatrixXf q_batch = policy.last_q_values();
    for (size_t i = 0; i < obs.size(); ++i) {
      core::Move single;
      policy.Act(std::span(&obs[i], 1), std::span(&single, 1));
      EXPECT_EQ(single, batched[i]) << "agent " << i;
      EXPECT_NEAR((policy.last_q_values().col(0) - q_batch.col(i)).cwiseAbs().maxCoeff(), 0.0f,
                  1e-5f);
    }
  }
}

TEST(MadqnPolicy, TakesTheArgmaxOfTheNetwork) {
  // A network whose output ignores the input and prefers "down" (index 7).
  auto m = std::make_shared<QModel>();
  m->net = Mlp({14, 4, 9});
  m->net.bias(1)(7) = 1.0f;
  m->net.bias(1)(2) = 0.5f;
  MadqnPolicy policy(m);
  const std::vector<core::Observation> obs = SomeObservations();
  std::vector<core::Move> moves(obs.size());
  policy.Act(obs, moves);
  for (const core::Move mv : moves) EXPECT_EQ(mv, core::Move::kDown);
  const float q[9] = {0, 3, 1, 3, 0, 0, 0, 0, 0};
  EXPECT_EQ(ArgMax(q, 9), 1);  // ties go to the lower index
}

TEST(MadqnPolicy, RejectsAnotherCameraSize) {
  MadqnPolicy policy(RandomModel(FeatureLayout::kPaper, 1));
  std::vector<core::Observation> obs = SomeObservations();
  obs.resize(1);
  obs[0].image.h = 5;
  obs[0].image.w = 5;
  core::Move out;
  EXPECT_THROW(policy.Act(obs, std::span(&out, 1)), Error);
}

TEST(ExtendedFeatures, EncodeImageNeighbourAndHeuristic) {
  const std::vector<core::Observation> obs = SomeObservations();
  std::vector<float> f(FeatureSize(FeatureLayout::kExtended, 3, 3));
  for (const core::Observation& o : obs) {
    WriteFeatures(FeatureLayout::kExtended, o, f);
    for (int i = 0; i < 9; ++i) {
      EXPECT_EQ(f[i], o.image.pixels[i] == core::Tree::kOnFire ? 1.0f : 0.0f);
      EXPECT_EQ(f[9 + i], o.image.pixels[i] == core::Tree::kBurnt ? 1.0f : 0.0f);
    }
    EXPECT_EQ(f[20], core::MustYield(o) ? 1.0f : 0.0f);
    ASSERT_TRUE(o.nearest.has_value());
    EXPECT_FLOAT_EQ(f[23], std::clamp((o.nearest->p.x - o.p.x) / 2.0f, -1.0f, 1.0f));
    EXPECT_FLOAT_EQ(f[24], std::clamp((o.nearest->p.y - o.p.y) / 2.0f, -1.0f, 1.0f));
    int hot = -1;
    for (int m = 0; m < 9; ++m) {
      if (f[26 + m] == 1.0f) hot = m;
    }
    EXPECT_EQ(hot, core::Index(core::HeuristicMove(o)));
  }
  std::vector<float> paper(14);
  std::vector<float> core_paper(14);
  WriteFeatures(FeatureLayout::kPaper, obs[0], paper);
  core::MakeFeatures(obs[0], core_paper);
  EXPECT_EQ(paper, core_paper);
}

TEST(MadqnPolicy, FactoryLoadsTheFileOnceAndSharesIt) {
  const std::string path = ::testing::TempDir() + "/factory.ffm";
  QModel m;
  m.net = Mlp({14, 8, 9});
  core::Rng rng(2);
  m.net.Initialize(rng);
  SaveModel(path, m);
  const core::PolicyFactory factory = core::MakePolicyFactory("madqn", path);
  std::remove(path.c_str());  // copies must not need the file any more
  auto a = factory();
  auto b = factory();
  EXPECT_EQ(a->name(), "madqn");
  const auto* pa = dynamic_cast<const MadqnPolicy*>(a.get());
  const auto* pb = dynamic_cast<const MadqnPolicy*>(b.get());
  ASSERT_NE(pa, nullptr);
  ASSERT_NE(pb, nullptr);
  EXPECT_EQ(&pa->model(), &pb->model());
  EXPECT_THROW(core::MakePolicyFactory("madqn", path), Error);
}

TEST(MadqnPolicy, ShippedDefaultModelLoads) {
  const core::PolicyFactory factory = core::MakePolicyFactory("madqn", "");
  auto policy = factory();
  const auto* p = dynamic_cast<const MadqnPolicy*>(policy.get());
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->model().net.output_size(), 9);
  // Small enough to ship in the repository (a few MB at most).
  EXPECT_LT(p->model().net.num_params() * 4, 4 * 1024 * 1024);
}

TEST(MadqnPolicy, InferenceRunsUnderFlushToZero) {
  EXPECT_FALSE(ScopedFlushDenormals::Active());
  {
    ScopedFlushDenormals ftz;
    EXPECT_TRUE(ScopedFlushDenormals::Active());
    volatile float tiny = 1e-38f;
    volatile float scaled = tiny * 1e-3f;  // a denormal result flushes to zero
    EXPECT_EQ(scaled, 0.0f);
  }
  EXPECT_FALSE(ScopedFlushDenormals::Active());
}

}  // namespace
}  // namespace firefleet::learning
