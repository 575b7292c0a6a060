// Wind and slope in the spread probability (Alexandridis et al. 2008; docs/design.md "Wind,
// terrain and several ignitions"). Statistical tests use fixed seeds; tolerances are stated.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>

#include "runtime/core/check.h"
#include "runtime/core/forest.h"
#include "runtime/core/simulator.h"
#include "tests/core/test_util.h"

namespace firefleet::core {
namespace {

// A terrain of `h` x `w` cells rising `rise_per_col` metres per column (a tilt towards +x).
std::shared_ptr<const Terrain> Tilt(int h, int w, double rise_per_col, double cell_m = 10.0) {
  std::vector<double> e;
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) e.push_back(rise_per_col * c);
  }
  return std::make_shared<const Terrain>(h, w, std::move(e), cell_m, "tilt");
}

// Binomial tolerance: 4.5 standard deviations of a proportion estimated from n samples.
double Tolerance(double p, int n) { return 4.5 * std::sqrt(p * (1 - p) / n) + 1e-9; }

// Fraction of `trials` single updates after which the centre of a 3 x 3 forest, burning
// neighbours drawn as in ForestFromRows, is on fire.
double CentreIgnites(const std::vector<std::string>& rows, const ForestParams& base, int trials) {
  ForestParams params = base;
  params.height = params.width = 3;
  std::vector<Tree> cells;
  for (const std::string& row : rows) {
    for (const char ch : row) cells.push_back(ch == 'F' ? Tree::kOnFire : Tree::kHealthy);
  }
  int hits = 0;
  for (int s = 0; s < trials; ++s) {
    Forest forest(params, {});
    forest.Restore(cells, 0);
    Rng rng(5000 + s);
    forest.Update(rng);
    hits += forest.At(1, 1) == Tree::kOnFire;
  }
  return static_cast<double>(hits) / trials;
}

// Digests of `firefleet sim` before wind and terrain existed (commit 02a26d5).
TEST(WindTerrain, NoWindFlatOneIgnitionKeepsTodaysDigests) {
  struct Known {
    int agents;
    std::uint64_t seed;
    const char* digest;
  };
  const Known known[] = {{0, 0, "b4458d68a9b8da9d"},  {0, 1, "32f774578ffefe47"},
                         {0, 99999, "8d84c7c9b20c0fff"}, {10, 0, "9a9faa0e75e11575"},
                         {10, 1, "f27dd7845744af95"},  {10, 7, "0967c5e4a8e0449f"}};
  HeuristicPolicy policy;
  for (const Known& k : known) {
    WorldConfig plain;
    plain.agents = k.agents;
    WorldConfig flat = plain;  // a wind direction without speed, flat terrain, one ignition
    flat.forest.wind_direction = 123.0;
    flat.forest.terrain = Tilt(50, 50, 0.0);
    flat.ignitions = 1;
    EXPECT_EQ(RunEpisode(plain, k.seed, &policy).forest_digest, k.digest) << k.seed;
    EXPECT_EQ(RunEpisode(flat, k.seed, &policy).forest_digest, k.digest) << k.seed;
  }
}

TEST(WindTerrain, IsotropicOnlyWithoutWindAndSlope) {
  ForestParams p;
  EXPECT_TRUE(p.Isotropic());
  p.wind_direction = 45.0;
  EXPECT_TRUE(p.Isotropic());
  p.terrain = Tilt(50, 50, 0.0);
  EXPECT_TRUE(p.Isotropic());
  p.terrain = Tilt(50, 50, 1.0);
  EXPECT_FALSE(p.Isotropic());
  p.terrain = nullptr;
  p.wind_speed = 0.5;
  EXPECT_FALSE(p.Isotropic());
}

TEST(WindTerrain, WindFactorIsAlexandridisForm) {
  const double v = 8.0;
  // Wind to +x: spreading from the left neighbour goes with the wind (theta = 0).
  EXPECT_DOUBLE_EQ(WindFactor(v, 0.0, Side::kLeft), std::exp(0.045 * v));
  EXPECT_NEAR(WindFactor(v, 0.0, Side::kRight), std::exp(0.045 * v) * std::exp(-2 * 0.131 * v),
              1e-12);
  // Crosswind: theta = 90 degrees either way.
  const double cross = std::exp(0.045 * v) * std::exp(-0.131 * v);
  EXPECT_NEAR(WindFactor(v, 0.0, Side::kAbove), cross, 1e-12);
  EXPECT_NEAR(WindFactor(v, 0.0, Side::kBelow), cross, 1e-12);
  // Wind to +y (90): towards row 0, so spreading from the cell below goes with it.
  EXPECT_NEAR(WindFactor(v, 90.0, Side::kBelow), std::exp(0.045 * v), 1e-12);
  EXPECT_NEAR(WindFactor(v, 450.0, Side::kBelow), std::exp(0.045 * v), 1e-12);
  EXPECT_DOUBLE_EQ(WindFactor(0.0, 37.0, Side::kAbove), 1.0);
}

TEST(WindTerrain, SpreadProbabilityIsClippedProductPerSide) {
  ForestParams p;
  p.height = p.width = 3;
  p.wind_speed = 10.0;
  const Forest forest(p, {});
  for (const Side side : {Side::kAbove, Side::kBelow, Side::kLeft, Side::kRight}) {
    EXPECT_NEAR(forest.SpreadProbability(1, 1, side),
                std::min(1.0, 0.2763 * WindFactor(10.0, 0.0, side)), 1e-15);
  }
  p.wind_speed = 60.0;  // exp(0.045 * 60) = 14.9: downwind clipped to 1
  EXPECT_EQ(Forest(p, {}).SpreadProbability(1, 1, Side::kLeft), 1.0);
}

// One update, 20,000 draws per case (4.5 sd binomial tolerance): each burning neighbour ignites
// with its own direction's probability, and several compose as 1 - prod(1 - p).
TEST(WindTerrain, IgnitionFromEachSideFollowsTheWind) {
  constexpr int kTrials = 20000;
  ForestParams p;
  p.wind_speed = 8.0;  // to +x
  const double down = 0.2763 * WindFactor(8.0, 0.0, Side::kLeft);
  const double up = 0.2763 * WindFactor(8.0, 0.0, Side::kRight);
  const double cross = 0.2763 * WindFactor(8.0, 0.0, Side::kAbove);
  EXPECT_NEAR(CentreIgnites({"...", "F..", "..."}, p, kTrials), down, Tolerance(down, kTrials));
  EXPECT_NEAR(CentreIgnites({"...", "..F", "..."}, p, kTrials), up, Tolerance(up, kTrials));
  EXPECT_NEAR(CentreIgnites({".F.", "...", "..."}, p, kTrials), cross, Tolerance(cross, kTrials));
  const double all = 1 - (1 - down) * (1 - up) * (1 - cross) * (1 - cross);
  EXPECT_NEAR(CentreIgnites({".F.", "F.F", ".F."}, p, kTrials), all, Tolerance(all, kTrials));
}

TEST(WindTerrain, IgnitionIsLikelierUphill) {
  constexpr int kTrials = 20000;
  ForestParams p;
  p.terrain = Tilt(3, 3, 10.0 * std::tan(10.0 * std::numbers::pi / 180));  // 10 degrees up +x
  const double uphill = 0.2763 * std::exp(0.078 * 10.0);
  const double downhill = 0.2763 * std::exp(-0.078 * 10.0);
  // From the left neighbour the fire climbs into the centre; from the right it runs down.
  EXPECT_NEAR(CentreIgnites({"...", "F..", "..."}, p, kTrials), uphill,
              Tolerance(uphill, kTrials));
  EXPECT_NEAR(CentreIgnites({"...", "..F", "..."}, p, kTrials), downhill,
              Tolerance(downhill, kTrials));
  EXPECT_NEAR(CentreIgnites({".F.", "...", "..."}, p, kTrials), 0.2763,
              Tolerance(0.2763, kTrials));
}

// Mean shift of the burnt-tree centroid from the fire alert over `episodes` uncontrolled
// episodes, and its standard error, per axis.
struct Drift {
  Vec2d mean;
  Vec2d se;
};
Drift BurntDrift(const WorldConfig& config, int episodes) {
  double sx = 0, sy = 0, sxx = 0, syy = 0;
  for (int s = 0; s < episodes; ++s) {
    const EpisodeResult r = RunEpisode(config, 300 + s, nullptr);
    const Vec2d q = FireCentre(config.forest.height, config.InitialFire());
    const Vec2d c = r.burnt_centroid.value();
    sx += c.x - q.x;
    sy += c.y - q.y;
    sxx += (c.x - q.x) * (c.x - q.x);
    syy += (c.y - q.y) * (c.y - q.y);
  }
  const double n = episodes;
  const Vec2d mean{sx / n, sy / n};
  return {mean, {std::sqrt((sxx / n - mean.x * mean.x) / n),
                 std::sqrt((syy / n - mean.y * mean.y) / n)}};
}

// A slower fire (p_spread 0.2) that rarely reaches the edges, so the centroid can move.
WorldConfig SlowFire() {
  WorldConfig c;
  c.agents = 0;
  c.forest.p_spread = 0.2;
  return c;
}

// 150 episodes each: the along-wind shift exceeds 5 standard errors and 1 cell (measured at
// 5 m/s: 3.92 +- 0.34 to +x, 3.88 +- 0.34 to +y); the crosswise one stays within 4 standard
// errors of 0.
TEST(WindTerrain, UncontrolledFireDriftsDownwind) {
  for (const double dir : {0.0, 90.0}) {
    WorldConfig c = SlowFire();
    c.forest.wind_speed = 5.0;
    c.forest.wind_direction = dir;
    const Drift d = BurntDrift(c, 150);
    const double along = dir == 0.0 ? d.mean.x : d.mean.y;
    const double along_se = dir == 0.0 ? d.se.x : d.se.y;
    const double cross = dir == 0.0 ? d.mean.y : d.mean.x;
    const double cross_se = dir == 0.0 ? d.se.y : d.se.x;
    EXPECT_GT(along, 5 * along_se) << "wind to " << dir;
    EXPECT_GT(along, 1.0) << "wind to " << dir;
    EXPECT_LT(std::abs(cross), 4 * cross_se) << "wind to " << dir;
  }
  // Without wind neither axis moves.
  const Drift calm = BurntDrift(SlowFire(), 150);
  EXPECT_LT(std::abs(calm.mean.x), 4 * calm.se.x);
  EXPECT_LT(std::abs(calm.mean.y), 4 * calm.se.y);
}

// The same measure on a 10-degree tilt rising towards +x: the fire climbs (measured 1.11 +- 0.17
// cells; across 0.00 +- 0.05). p_spread 0.16: the tilt speeds the fire up, and a fire that burns
// the whole forest has its centroid in the middle.
TEST(WindTerrain, UncontrolledFireRunsUphill) {
  WorldConfig c = SlowFire();
  c.forest.p_spread = 0.16;
  c.forest.terrain = Tilt(50, 50, 10.0 * std::tan(10.0 * std::numbers::pi / 180));
  const Drift d = BurntDrift(c, 150);
  EXPECT_GT(d.mean.x, 5 * d.se.x) << d.se.x;
  EXPECT_GT(d.mean.x, 0.5);
  EXPECT_LT(std::abs(d.mean.y), 4 * d.se.y);
}

// A fuel map's beta replaces the global one cell by cell: beta 1 never burns out, beta 0 burns
// out at the first update, and retardant lowers each by delta_beta (clipped at 0).
TEST(WindTerrain, FuelMapSetsBetaPerCell) {
  ForestParams p;
  p.height = 1;
  p.width = 3;
  p.fuel = std::make_shared<const FuelMap>(FuelMap{1, 3, {1.0, 0.0, 0.5}, "fuel"});
  constexpr int kTrials = 20000;
  int keeps[3] = {0, 0, 0};
  int treated_keeps = 0;
  for (int s = 0; s < kTrials; ++s) {
    const std::vector<Cell> fire = {{0, 0}, {0, 1}, {0, 2}};
    Forest forest(p, fire);
    forest.DropRetardant(0, 0);
    Rng rng(900 + s);
    forest.Update(rng);
    treated_keeps += forest.At(0, 0) == Tree::kOnFire;
    keeps[1] += forest.At(0, 1) == Tree::kOnFire;
    keeps[2] += forest.At(0, 2) == Tree::kOnFire;
  }
  const double treated = 1.0 - 0.54289;
  EXPECT_NEAR(static_cast<double>(treated_keeps) / kTrials, treated, Tolerance(treated, kTrials));
  EXPECT_EQ(keeps[1], 0);
  EXPECT_NEAR(static_cast<double>(keeps[2]) / kTrials, 0.5, Tolerance(0.5, kTrials));
  // A uniform map equal to beta takes the per-cell path with the same probabilities and the
  // same draws: the same episodes bit for bit.
  WorldConfig plain;
  plain.agents = 0;
  WorldConfig uniform = plain;
  uniform.forest.fuel = std::make_shared<const FuelMap>(
      FuelMap{50, 50, std::vector<double>(2500, 0.9048), "uniform"});
  for (int s = 0; s < 20; ++s) {
    EXPECT_EQ(RunEpisode(uniform, s, nullptr).forest_digest,
              RunEpisode(plain, s, nullptr).forest_digest);
  }
}

TEST(WindTerrain, BadWindAndTerrainSizeAreRejected) {
  ForestParams p;
  p.wind_speed = -1.0;
  EXPECT_THROW(p.Validate(), Error);
  p.wind_speed = NAN;
  EXPECT_THROW(p.Validate(), Error);
  p.wind_speed = 3.0;
  p.wind_direction = INFINITY;
  EXPECT_THROW(p.Validate(), Error);
  p.wind_direction = 0.0;
  p.terrain = Tilt(40, 50, 1.0);
  try {
    p.Validate();
    ADD_FAILURE() << "a 40 x 50 terrain under a 50 x 50 forest was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("40 x 50"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace firefleet::core
