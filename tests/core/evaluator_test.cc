// Monte Carlo evaluation and the heuristic's statistics against the paper.
#include <gtest/gtest.h>

#include <cmath>

#include "runtime/core/check.h"
#include "runtime/core/evaluator.h"
#include "runtime/core/learning/policy_factory.h"

namespace firefleet::core {
namespace {

TEST(Evaluator, ResultsDoNotDependOnThreadCount) {
  WorldConfig config;
  config.agents = 10;
  const PolicyFactory factory = MakePolicyFactory("heuristic");
  const EvalSummary one = Evaluate(config, factory, 100, 40, 1);
  const EvalSummary two = Evaluate(config, factory, 100, 40, 2);
  ASSERT_EQ(one.results.size(), 40u);
  for (size_t i = 0; i < one.results.size(); ++i) {
    EXPECT_EQ(one.results[i].seed, 100 + i);
    EXPECT_EQ(one.results[i].forest_digest, two.results[i].forest_digest);
  }
  EXPECT_DOUBLE_EQ(one.mean_f, two.mean_f);
  EXPECT_NEAR(one.loss + one.limited + one.win, 1.0, 1e-12);
}

TEST(Evaluator, OutcomeClassesUseTheSpecThresholds) {
  EXPECT_EQ(Classify(0.2), Outcome::kLoss);
  EXPECT_EQ(Classify(0.2000001), Outcome::kLimited);
  EXPECT_EQ(Classify(0.8), Outcome::kLimited);
  EXPECT_EQ(Classify(0.81), Outcome::kWin);
}

// The paper's Table II, heuristic, 10 agents, 4 x 4 fire, unlimited: 61.9 / 0.2 / 37.9 %.
// 1,000 episodes; a win fraction's standard error is ~1.5 points, so +-6 points is ~4 sigma.
TEST(Evaluator, HeuristicTenAgentsMatchesThePaper) {
  WorldConfig config;
  config.agents = 10;
  const EvalSummary s = Evaluate(config, MakePolicyFactory("heuristic"), 0, 1000, 2);
  EXPECT_NEAR(s.win, 0.379, 0.06);
  EXPECT_NEAR(s.loss, 0.619, 0.06);
  EXPECT_LT(s.limited, 0.02);
}

TEST(Evaluator, HeuristicBeatsNoAgents) {
  WorldConfig with;
  with.agents = 10;
  WorldConfig without;
  without.agents = 0;
  const EvalSummary a = Evaluate(with, MakePolicyFactory("heuristic"), 0, 200, 2);
  const EvalSummary b = Evaluate(without, {}, 0, 200, 2);
  EXPECT_EQ(b.win, 0.0);
  EXPECT_GT(a.win, 0.25);
  EXPECT_GT(a.mean_f, b.mean_f + 0.2);
}

TEST(Evaluator, RejectsZeroEpisodesAndUnknownPolicy) {
  WorldConfig config;
  EXPECT_THROW(Evaluate(config, MakePolicyFactory("heuristic"), 0, 0, 1), Error);
  EXPECT_THROW(MakePolicyFactory("genius"), Error);
}

}  // namespace
}  // namespace firefleet::core
