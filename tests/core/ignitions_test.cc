// Several ignitions (WorldConfig::ignitions): K non-overlapping F x F blocks drawn from the
// world's generator; K = 1 is SPEC §1's centred block with the generator's stream untouched.
#include <gtest/gtest.h>

#include <set>
#include <utility>

#include "runtime/core/check.h"
#include "runtime/core/simulator.h"
#include "runtime/core/world.h"

namespace firefleet::core {
namespace {

// Checks that `cells` are k blocks of f x f, each inside, none overlapping another.
void ExpectBlocks(std::span<const Cell> cells, int height, int width, int f, int k) {
  ASSERT_EQ(static_cast<int>(cells.size()), k * f * f);
  std::set<std::pair<int, int>> seen;
  for (int b = 0; b < k; ++b) {
    const Cell corner = cells[b * f * f];
    for (int i = 0; i < f * f; ++i) {
      const Cell c = cells[b * f * f + i];
      EXPECT_EQ(c.row, corner.row + i / f);
      EXPECT_EQ(c.col, corner.col + i % f);
      EXPECT_TRUE(c.row >= 0 && c.row < height && c.col >= 0 && c.col < width);
      EXPECT_TRUE(seen.insert({c.row, c.col}).second) << "cell " << c.row << ", " << c.col;
    }
  }
}

TEST(Ignitions, OneIgnitionIsTheCentredBlockAndTheSameEpisode) {
  WorldConfig config;
  const World world(config, 5);
  const std::vector<Cell> centred = CenteredBlock(50, 50, 4);
  ASSERT_EQ(world.initial_fire().size(), centred.size());
  for (size_t i = 0; i < centred.size(); ++i) EXPECT_EQ(world.initial_fire()[i], centred[i]);
  EXPECT_EQ(world.q_fire(), (Vec2d{25.5, 25.5}));
  // Pinned before ignitions existed (commit 02a26d5, `firefleet sim --agents 10 --seed 7`).
  HeuristicPolicy policy;
  EXPECT_EQ(RunEpisode(config, 7, &policy).forest_digest, "0967c5e4a8e0449f");
}

TEST(Ignitions, SeveralBlocksAreSeededInsideAndDisjoint) {
  WorldConfig config;
  config.agents = 0;
  config.ignitions = 3;
  std::set<std::vector<std::pair<int, int>>> placements;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const World a(config, seed);
    const World b(config, seed);
    ExpectBlocks(a.initial_fire(), 50, 50, 4, 3);
    std::vector<std::pair<int, int>> cells;
    for (size_t i = 0; i < a.initial_fire().size(); ++i) {
      EXPECT_EQ(a.initial_fire()[i], b.initial_fire()[i]);  // same seed, same places
      cells.push_back({a.initial_fire()[i].row, a.initial_fire()[i].col});
    }
    placements.insert(cells);
    EXPECT_EQ(a.forest().on_fire(), 48);
  }
  EXPECT_GT(placements.size(), 45u);  // seeds move the blocks
}

TEST(Ignitions, PackedBlocksFallBackToTheTiling) {
  // 144 blocks of 4 x 4 is the whole 12 x 12 tiling of a 50 x 50 forest: random places jam
  // long before that, and the tiling takes over.
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    Rng rng(seed);
    const std::vector<Cell> cells = PlaceIgnitions(50, 50, 4, 144, rng);
    ExpectBlocks(cells, 50, 50, 4, 144);
  }
  Rng rng(1);
  ExpectBlocks(PlaceIgnitions(10, 10, 10, 1, rng), 10, 10, 10, 1);
}

TEST(Ignitions, TooManyOrWithAnExplicitListAreErrors) {
  WorldConfig config;
  config.ignitions = 145;
  try {
    config.Validate();
    ADD_FAILURE() << "145 blocks of 4 x 4 accepted in 50 x 50";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("at most 144"), std::string::npos) << e.what();
  }
  config.ignitions = 0;
  EXPECT_THROW(config.Validate(), Error);
  config.ignitions = 2;
  config.fires = 10;
  config.forest.height = config.forest.width = 19;  // one 10 x 10 tile only
  EXPECT_THROW(config.Validate(), Error);
  config.forest.height = config.forest.width = 50;
  config.initial_fire = {{1, 1}};
  EXPECT_THROW(config.Validate(), Error);
}

}  // namespace
}  // namespace firefleet::core
