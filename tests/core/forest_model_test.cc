// The fire model of SPEC §1 / the paper's Table I, rule by rule.
#include <gtest/gtest.h>

#include <cmath>

#include "runtime/core/check.h"
#include "runtime/core/forest.h"
#include "runtime/core/simulator.h"
#include "tests/core/test_util.h"

namespace firefleet::core {
namespace {

using testing::ForestFromRows;

// Binomial tolerance: 4.5 standard deviations of a proportion estimated from n samples.
double Tolerance(double p, int n) { return 4.5 * std::sqrt(p * (1 - p) / n) + 1e-9; }

// Fraction of `trials` single updates (seeds 0..trials-1) after which (row, col) is `state`.
template <typename MakeForest>
double FractionAfterOneUpdate(MakeForest make, int row, int col, Tree state, int trials) {
  int hits = 0;
  for (int s = 0; s < trials; ++s) {
    Forest f = make();
    Rng rng(1000 + s);
    f.Update(rng);
    hits += f.At(row, col) == state;
  }
  return static_cast<double>(hits) / trials;
}

TEST(ForestModel, CentredFourByFourBlockCoversRows23To26) {
  const std::vector<Cell> block = CenteredBlock(50, 50, 4);
  ASSERT_EQ(block.size(), 16u);
  for (const Cell& c : block) {
    EXPECT_GE(c.row, 23);
    EXPECT_LE(c.row, 26);
    EXPECT_GE(c.col, 23);
    EXPECT_LE(c.col, 26);
  }
  EXPECT_EQ(CenteredBlock(50, 50, 10).size(), 100u);
}

TEST(ForestModel, IgnitionProbabilityIsOneMinusOneMinusPToTheN) {
  constexpr int kTrials = 20000;
  // Centre cell healthy with n = 1..4 burning 4-neighbours.
  const std::vector<std::vector<std::string>> by_n = {
      {".F.", "...", "..."},
      {".F.", "F..", "..."},
      {".F.", "F.F", "..."},
      {".F.", "F.F", ".F."},
  };
  const double p = 0.2763;
  for (int n = 1; n <= 4; ++n) {
    const double expected = 1 - std::pow(1 - p, n);
    const double got = FractionAfterOneUpdate([&] { return ForestFromRows(by_n[n - 1]); }, 1, 1,
                                              Tree::kOnFire, kTrials);
    EXPECT_NEAR(got, expected, Tolerance(expected, kTrials)) << "n = " << n;
  }
}

TEST(ForestModel, DiagonalFireDoesNotIgnite) {
  const double got = FractionAfterOneUpdate(
      [] { return ForestFromRows({"F.F", "...", "F.F"}, 1.0); }, 1, 1, Tree::kOnFire, 200);
  EXPECT_EQ(got, 0.0);
}

TEST(ForestModel, BurningTreeKeepsBurningWithProbabilityBeta) {
  constexpr int kTrials = 20000;
  const double got = FractionAfterOneUpdate([] { return ForestFromRows({"BBB", "BFB", "BBB"}); },
                                            1, 1, Tree::kOnFire, kTrials);
  EXPECT_NEAR(got, 0.9048, Tolerance(0.9048, kTrials));
}

TEST(ForestModel, RetardantLowersStayProbabilityToBetaMinusDeltaBeta) {
  constexpr int kTrials = 20000;
  const double got = FractionAfterOneUpdate(
      [] {
        Forest f = ForestFromRows({"BBB", "BFB", "BBB"});
        EXPECT_TRUE(f.DropRetardant(1, 1));
        return f;
      },
      1, 1, Tree::kOnFire, kTrials);
  const double expected = 0.9048 - 0.54289;
  EXPECT_NEAR(got, expected, Tolerance(expected, kTrials));
}

TEST(ForestModel, DropsDoNotCompound) {
  // Same seed, one drop vs three drops on the same tree: identical futures.
  for (int s = 0; s < 200; ++s) {
    Forest once = ForestFromRows({"BBB", "BFB", "BBB"});
    Forest thrice = once;
    once.DropRetardant(1, 1);
    for (int k = 0; k < 3; ++k) thrice.DropRetardant(1, 1);
    Rng a(s);
    Rng b(s);
    once.Update(a);
    thrice.Update(b);
    ASSERT_EQ(once.cells(), thrice.cells()) << "seed " << s;
  }
}

TEST(ForestModel, RetardantMarksClearAfterAnUpdate) {
  Forest f = ForestFromRows({"BBB", "BFB", "BBB"}, 0.2763, 1.0, 0.5);
  f.DropRetardant(1, 1);
  EXPECT_TRUE(f.HasRetardant(1, 1));
  Rng rng(3);
  f.Update(rng);
  EXPECT_FALSE(f.HasRetardant(1, 1));
}

TEST(ForestModel, RetardantOnHealthyOrBurntTreeHasNoEffect) {
  Forest f = ForestFromRows({"B.", ".."});
  EXPECT_FALSE(f.DropRetardant(0, 0));
  EXPECT_FALSE(f.DropRetardant(0, 1));
  EXPECT_FALSE(f.DropRetardant(-1, 0));
  EXPECT_FALSE(f.HasRetardant(0, 0));
}

TEST(ForestModel, BurntTreesStayBurnt) {
  Forest f = ForestFromRows({"BFB", "FBF", "BFB"}, 1.0, 1.0, 0.0);
  for (int s = 0; s < 50; ++s) {
    Rng rng(s);
    f.Update(rng);
    EXPECT_EQ(f.At(1, 1), Tree::kBurnt);
    EXPECT_EQ(f.At(0, 0), Tree::kBurnt);
  }
}

TEST(ForestModel, HealthyNeverBurnsOutDirectlyAndFireNeverHeals) {
  // Table I zeros: H -> B and F -> H never happen.
  for (int s = 0; s < 500; ++s) {
    Forest f = ForestFromRows({".F.", "F.F", ".F."});
    Rng rng(s);
    f.Update(rng);
    EXPECT_NE(f.At(1, 1), Tree::kBurnt);
    EXPECT_NE(f.At(0, 1), Tree::kHealthy);
  }
}

TEST(ForestModel, UpdateIsSynchronous) {
  // p_spread = 1 and beta = 1: one update ignites only the direct neighbours, never a chain.
  Forest f = ForestFromRows({"..F.."}, 1.0, 1.0, 0.0);
  Rng rng(1);
  f.Update(rng);
  EXPECT_EQ(f.At(0, 0), Tree::kHealthy);
  EXPECT_EQ(f.At(0, 1), Tree::kOnFire);
  EXPECT_EQ(f.At(0, 3), Tree::kOnFire);
  EXPECT_EQ(f.At(0, 4), Tree::kHealthy);
}

TEST(ForestModel, NoWrapAroundAtTheEdges) {
  Forest f = ForestFromRows({"F...", "....", "....", "...."}, 1.0, 1.0, 0.0);
  Rng rng(1);
  f.Update(rng);
  EXPECT_EQ(f.At(0, 3), Tree::kHealthy);
  EXPECT_EQ(f.At(3, 0), Tree::kHealthy);
  EXPECT_EQ(f.At(0, 1), Tree::kOnFire);
  EXPECT_EQ(f.At(1, 0), Tree::kOnFire);
}

TEST(ForestModel, CellsOutsideTheLatticeReadHealthy) {
  Forest f = ForestFromRows({"FF", "FF"});
  EXPECT_EQ(f.At(-1, 0), Tree::kHealthy);
  EXPECT_EQ(f.At(0, 2), Tree::kHealthy);
  EXPECT_EQ(f.At(2, 2), Tree::kHealthy);
}

TEST(ForestModel, CountsStayConsistent) {
  ForestParams params;
  Forest f(params, CenteredBlock(50, 50, 4));
  Rng rng(9);
  while (f.HasFire()) {
    f.Update(rng);
    int h = 0, fire = 0, b = 0;
    for (Tree t : f.cells()) {
      h += t == Tree::kHealthy;
      fire += t == Tree::kOnFire;
      b += t == Tree::kBurnt;
    }
    ASSERT_EQ(h, f.healthy());
    ASSERT_EQ(fire, f.on_fire());
    ASSERT_EQ(b, f.burnt());
  }
}

TEST(ForestModel, SameSeedSameEpisodeAndDigest) {
  ForestParams params;
  auto run = [&](std::uint64_t seed) {
    Forest f(params, CenteredBlock(50, 50, 4));
    Rng rng(seed);
    while (f.HasFire()) f.Update(rng);
    return f.DigestHex();
  };
  EXPECT_EQ(run(42), run(42));
  EXPECT_NE(run(42), run(43));
  EXPECT_EQ(run(42).size(), 16u);
}

TEST(ForestModel, DigestDependsOnEveryCell) {
  Forest a = ForestFromRows({"...", "...", "..."});
  Forest b = ForestFromRows({"...", "...", "..B"});
  Forest c = ForestFromRows({"..B", "...", "..."});
  EXPECT_NE(a.Digest(), b.Digest());
  EXPECT_NE(b.Digest(), c.Digest());
}

// SPEC §1 reference statistics (authors' simulator, 1,000 episodes, no agents): every episode
// a loss, mean f = 0.0031, mean length 139.6 +- 12.6 (sd). Tolerances: f +- 0.0005 and length
// +- 2 updates (about 5 standard errors of the mean).
TEST(ForestModel, UncontrolledFireMatchesReferenceStatistics) {
  WorldConfig config;
  config.agents = 0;
  double sum_f = 0.0;
  double sum_t = 0.0;
  int losses = 0;
  constexpr int kEpisodes = 1000;
  for (int s = 0; s < kEpisodes; ++s) {
    const EpisodeResult r = RunEpisode(config, s, nullptr);
    sum_f += r.f;
    sum_t += r.t_final;
    losses += Classify(r.f) == Outcome::kLoss;
  }
  EXPECT_EQ(losses, kEpisodes);
  EXPECT_NEAR(sum_f / kEpisodes, 0.0031, 0.0005);
  EXPECT_NEAR(sum_t / kEpisodes, 139.6, 2.0);
}

TEST(ForestModel, RejectsBadParameters) {
  ForestParams p;
  p.p_spread = 1.5;
  EXPECT_THROW(p.Validate(), Error);
  p = {};
  p.beta = -0.1;
  EXPECT_THROW(p.Validate(), Error);
  p = {};
  p.height = -3;
  EXPECT_THROW(p.Validate(), Error);
  p = {};
  p.delta_beta = 0.95;  // more than beta
  EXPECT_THROW(p.Validate(), Error);
  EXPECT_THROW(CenteredBlock(5, 5, 6), Error);
  const std::vector<Cell> outside = {{5, 0}};
  EXPECT_THROW(Forest(ForestParams{5, 5}, outside), Error);
}

}  // namespace
}  // namespace firefleet::core
