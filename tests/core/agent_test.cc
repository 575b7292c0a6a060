// Sensors, radio, memory, features, the approach rule and the tank / refill rules (SPEC §2).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <set>
#include <utility>
#include <vector>

#include "runtime/core/bounds.h"
#include "runtime/core/brain.h"
#include "runtime/core/camera_image.h"
#include "runtime/core/cell_set.h"
#include "runtime/core/heuristic.h"
#include "runtime/core/nearest_agents.h"
#include "runtime/core/observation.h"
#include "runtime/core/reward.h"
#include "runtime/core/check.h"
#include "runtime/core/world.h"
#include "tests/core/test_util.h"

namespace firefleet::core {
namespace {

using testing::ForestFromRows;
using testing::ImageFromRows;

TEST(AgentFrame, XIsColumnPlusOneAndYPointsUp) {
  EXPECT_EQ(CellToAgentFrame(50, {0, 0}), (Vec2i{1, 50}));
  EXPECT_EQ(CellToAgentFrame(50, {49, 49}), (Vec2i{50, 1}));
  const Cell c = AgentFrameToCell(50, {5, 5});
  EXPECT_EQ(c, (Cell{45, 4}));
}

TEST(Camera, ImageIsCentredWithTopRowAtHighestY) {
  // 5 x 5 forest, agent at the centre cell (row 2, col 2) = agent frame (3, 3).
  const Forest f = ForestFromRows({".....", ".FB..", "..F..", "...B.", "....."});
  const Image img = TakeImage(f, {3, 3}, 3, 3);
  // Image rows are forest rows 1..3, cols 1..3.
  EXPECT_EQ(img.At(0, 0), Tree::kOnFire);
  EXPECT_EQ(img.At(0, 1), Tree::kBurnt);
  EXPECT_EQ(img.At(1, 1), Tree::kOnFire);
  EXPECT_EQ(img.At(2, 2), Tree::kBurnt);
  EXPECT_EQ(img.AtOffset(-1, 1), Tree::kOnFire);  // up-left
  EXPECT_EQ(img.AtOffset(1, -1), Tree::kBurnt);   // down-right
  EXPECT_EQ(img.Centre(), Tree::kOnFire);
}

TEST(Camera, OffForestPixelsReadHealthy) {
  const Forest f = ForestFromRows({"BBB", "BBB", "BBB"});
  // Agent at the top-left corner cell (row 0, col 0) = (1, 3).
  const Image img = TakeImage(f, {1, 3}, 3, 3);
  EXPECT_EQ(img.At(0, 0), Tree::kHealthy);
  EXPECT_EQ(img.At(0, 2), Tree::kHealthy);
  EXPECT_EQ(img.At(2, 0), Tree::kHealthy);
  EXPECT_EQ(img.At(1, 1), Tree::kBurnt);
  EXPECT_EQ(img.At(2, 2), Tree::kBurnt);
  // Far outside: all healthy.
  const Image away = TakeImage(f, {-10, 40}, 3, 3);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(away.pixels[i], Tree::kHealthy);
}

TEST(FireAlert, IsTheMeanInitialFirePosition) {
  const std::vector<Cell> block = CenteredBlock(50, 50, 4);
  const Vec2d q = FireCentre(50, block);
  EXPECT_DOUBLE_EQ(q.x, 25.5);
  EXPECT_DOUBLE_EQ(q.y, 25.5);
}

TEST(Beacon, NearestOtherAgentWithTiesToLowerId) {
  const std::vector<Beacon> beacons = {{0, {10, 10}}, {1, {12, 10}}, {2, {8, 10}}, {3, {10, 11}}};
  // From agent 0: agent 3 is at distance 1.
  EXPECT_EQ(NearestAgent(0, {10, 10}, beacons)->id, 3);
  // From agent 3 at (10, 11): agent 0 at distance 1 is nearest.
  EXPECT_EQ(NearestAgent(3, {10, 11}, beacons)->id, 0);
  // A point equidistant from 1 and 2 picks the lower id.
  const std::vector<Beacon> tie = {{5, {12, 10}}, {2, {8, 10}}, {7, {10, 10}}};
  EXPECT_EQ(NearestAgent(7, {10, 10}, tie)->id, 2);
  EXPECT_FALSE(NearestAgent(0, {1, 1}, std::vector<Beacon>{{0, {1, 1}}}).has_value());
}

TEST(Memory, BecomesTrueOnFireOrBurntCellAndStays) {
  AgentBrain brain(0, 0, RefillMode::kStation);
  Observation obs;
  obs.image = ImageFromRows({"FFF", "F.F", "FFF"});  // fire around, own cell healthy
  EXPECT_FALSE(brain.Sense(obs).memory);
  obs.image = ImageFromRows({"...", ".B.", "..."});
  EXPECT_TRUE(brain.Sense(obs).memory);
  obs.image = ImageFromRows({"...", "...", "..."});
  EXPECT_TRUE(brain.Sense(obs).memory);
}

TEST(IntervalMemory, RemembersWhereHeardAgentsStoodUntilTheNextModelUpdate) {
  AgentBrain brain(0, 10, RefillMode::kLegacy, 6);
  const auto bit = [](Move m) { return static_cast<std::uint16_t>(1u << Index(m)); };
  Observation obs;
  obs.p = {10, 10};
  obs.tau = 1;  // after step 0, in the interval of steps 0..5
  // Agent 1 stands right of us, agent 2 far away (out of reach this interval), then our own id.
  std::vector<Beacon> heard = {{1, {11, 10}}, {2, {30, 30}}, {0, {10, 10}}};
  Observation o = brain.Sense(obs, heard);
  EXPECT_EQ(o.treated, bit(Move::kStay) | bit(Move::kRight));
  EXPECT_EQ(brain.treated_cells().size(), 2u);  // (30, 30) is more than u_limit + 1 away
  // Next step: we moved up; agent 1 moved on. Both earlier cells are still remembered.
  obs.p = {10, 11};
  obs.tau = 2;
  heard = {{1, {12, 10}}};
  o = brain.Sense(obs, heard);
  EXPECT_EQ(o.treated, bit(Move::kStay) | bit(Move::kDown) | bit(Move::kDownRight));
  EXPECT_EQ(brain.treated_cells().size(), 4u);
  // Sensing the same step again (a replay) adds nothing.
  EXPECT_EQ(brain.Sense(obs, heard).treated, o.treated);
  EXPECT_EQ(brain.treated_cells().size(), 4u);
  // tau 6: the forest updated after step 5, so nothing is treated, not even our own cell.
  obs.tau = 6;
  o = brain.Sense(obs, heard);
  EXPECT_EQ(o.treated, 0);
  EXPECT_TRUE(brain.treated_cells().empty());
  obs.tau = 7;
  EXPECT_EQ(brain.Sense(obs, heard).treated, bit(Move::kStay));
  // Without a step (tau -1) or through the one-argument Sense the memory is not touched.
  obs.tau = -1;
  EXPECT_EQ(brain.Sense(obs, heard).treated, 0);
  EXPECT_EQ(brain.Sense(obs).treated, 0);
  EXPECT_EQ(brain.treated_cells().size(), 2u);
  EXPECT_THROW(AgentBrain(0, 10, RefillMode::kLegacy, 0), Error);
}

TEST(Features, LayoutIsImageThenRotationYieldAndNeighbourVectors) {
  Observation obs;
  obs.id = 4;
  obs.p = {30, 25};
  obs.q_fire = {25.0, 25.0};
  obs.image = ImageFromRows({"F..", ".B.", "..F"});
  obs.nearest = Beacon{2, {30, 28}};
  std::vector<float> s(kFeatureSize3x3);
  MakeFeatures(obs, s);
  ASSERT_EQ(s.size(), 14u);
  EXPECT_EQ(s[0], 1.0f);
  EXPECT_EQ(s[4], 2.0f);
  EXPECT_EQ(s[8], 1.0f);
  EXPECT_EQ(s[1], 0.0f);
  // p - q = (5, 0) -> unit (1, 0) -> rotated by -90 degrees: (0, -1).
  EXPECT_FLOAT_EQ(s[9], 0.0f);
  EXPECT_FLOAT_EQ(s[10], -1.0f);
  EXPECT_EQ(s[11], 1.0f);  // 4 > 2: must yield
  // p - p_j = (0, -3) -> (0, -1).
  EXPECT_FLOAT_EQ(s[12], 0.0f);
  EXPECT_FLOAT_EQ(s[13], -1.0f);
  obs.nearest = Beacon{7, {30, 28}};
  MakeFeatures(obs, s);
  EXPECT_EQ(s[11], 0.0f);
  obs.nearest.reset();
  MakeFeatures(obs, s);
  EXPECT_EQ(s[11], 0.0f);
  EXPECT_EQ(s[12], 0.0f);
  EXPECT_EQ(s[13], 0.0f);
}

TEST(Approach, MovesToTheNeighbourNearestTheFireInL1AndNeverStays) {
  const Vec2d q{25.5, 25.5};
  EXPECT_EQ(ApproachMove({10, 10}, q), Move::kUpRight);
  EXPECT_EQ(ApproachMove({40, 40}, q), Move::kDownLeft);
  EXPECT_EQ(ApproachMove({40, 25}, q), Move::kLeft);   // left and up-left tie (14): left first
  EXPECT_EQ(ApproachMove({25, 10}, q), Move::kUp);     // up and up-right tie: up first
  EXPECT_EQ(ApproachMove({25, 25}, q), Move::kUp);     // up, right, up-right tie at 1: up
  EXPECT_EQ(ApproachMove({25, 26}, q), Move::kRight);  // right, down, down-right tie: right
  EXPECT_EQ(ApproachMove({26, 26}, q), Move::kDown);   // down, left, down-left tie: down
  EXPECT_EQ(ApproachMove({26, 25}, q), Move::kUp);     // up and left tie: up
  // Standing exactly on an integer q_fire: all four axis moves tie; still never stay.
  EXPECT_EQ(ApproachMove({5, 5}, {5.0, 5.0}), Move::kUp);
}

// A brain with tank `d` that dumps on a burning target.
Observation FireAhead() {
  Observation obs;
  obs.image = ImageFromRows({".F.", "...", "..."});  // fire straight up
  obs.memory = true;
  return obs;
}

TEST(Bounds, FramesAreTheForestWithItsRimTheForestOrThePlane) {
  // A 10 high, 8 wide forest: x in 1..8, y in 1..10 (SPEC §2's agent frame).
  const Frame rim = AllowedFrame(Bounds::kRim, 10, 8);
  EXPECT_TRUE(rim.bounded);
  EXPECT_EQ(rim.lo, (Vec2i{0, 0}));
  EXPECT_EQ(rim.hi, (Vec2i{9, 11}));
  const Frame forest = AllowedFrame(Bounds::kForest, 10, 8);
  EXPECT_EQ(forest.lo, (Vec2i{1, 1}));
  EXPECT_EQ(forest.hi, (Vec2i{8, 10}));
  EXPECT_TRUE(forest.Contains({8, 10}));
  EXPECT_FALSE(forest.Contains({0, 5}));
  EXPECT_TRUE(rim.Contains({0, 5}));
  EXPECT_FALSE(rim.Contains({-1, 5}));
  const Frame none = AllowedFrame(Bounds::kNone, 10, 8);
  EXPECT_FALSE(none.bounded);
  EXPECT_TRUE(none.Contains({-1000, 1000}));
  for (const Bounds b : {Bounds::kNone, Bounds::kRim, Bounds::kForest}) {
    EXPECT_EQ(ParseBounds(BoundsName(b)), b);
  }
  EXPECT_THROW(ParseBounds("foo"), Error);
}

TEST(Bounds, AMoveThatLeavesIsClampedComponentByComponent) {
  const Frame f = AllowedFrame(Bounds::kForest, 10, 10);
  // Inside, away from the edge: every move is kept.
  for (int m = 0; m < kNumMoves; ++m) {
    EXPECT_EQ(BoundedMove(f, {5, 5}, static_cast<Move>(m)), static_cast<Move>(m));
  }
  // On the left edge: left goes nowhere, up-left goes up, down-left goes down.
  EXPECT_EQ(BoundedMove(f, {1, 5}, Move::kLeft), Move::kStay);
  EXPECT_EQ(BoundedMove(f, {1, 5}, Move::kUpLeft), Move::kUp);
  EXPECT_EQ(BoundedMove(f, {1, 5}, Move::kDownLeft), Move::kDown);
  EXPECT_EQ(BoundedMove(f, {1, 5}, Move::kRight), Move::kRight);
  // In the top-right corner: up-right stays, up goes nowhere, right goes nowhere.
  EXPECT_EQ(BoundedMove(f, {10, 10}, Move::kUpRight), Move::kStay);
  EXPECT_EQ(BoundedMove(f, {10, 10}, Move::kDownRight), Move::kDown);
  EXPECT_EQ(BoundedMove(f, {10, 10}, Move::kUpLeft), Move::kLeft);
  // Far outside (a start outside the frame): one step towards it, whatever was asked.
  EXPECT_EQ(BoundedMove(f, {-5, 20}, Move::kUpLeft), Move::kDownRight);
  EXPECT_EQ(BoundedMove(f, {-5, 5}, Move::kUp), Move::kUpRight);
  EXPECT_EQ(BoundedMove(f, {-5, 5}, Move::kStay), Move::kRight);
  // Unbounded: nothing changes.
  EXPECT_EQ(BoundedMove(Frame{}, {0, 0}, Move::kDownLeft), Move::kDownLeft);
}

TEST(Bounds, SenseMarksTheAllowedMovesOfTheBrainsFrame) {
  const auto bit = [](Move m) { return static_cast<std::uint16_t>(1u << Index(m)); };
  AgentBrain rim(0, 0, RefillMode::kStation, 6, AllowedFrame(Bounds::kRim, 10, 10));
  Observation obs;
  obs.p = {0, 0};  // the rim's bottom-left corner
  EXPECT_EQ(rim.Sense(obs).allowed,
            bit(Move::kStay) | bit(Move::kUp) | bit(Move::kRight) | bit(Move::kUpRight));
  obs.p = {5, 5};
  EXPECT_EQ(rim.Sense(obs).allowed, kAllMovesMask);
  obs.p = {-3, 5};  // three cells outside: no target is inside
  EXPECT_EQ(rim.Sense(obs).allowed, 0);
  AgentBrain free(0, 0, RefillMode::kStation);
  obs.p = {-3, 5};
  EXPECT_EQ(free.Sense(obs).allowed, kAllMovesMask);
}

TEST(Bounds, CommitExecutesTheBoundedMoveAndDropsWhereItLands) {
  // On the forest's top edge (y = H = 10) with fire straight up in the image (the rim, which
  // never burns in a real world; here it shows the drop follows the executed move).
  AgentBrain brain(0, 3, RefillMode::kStation, 6, AllowedFrame(Bounds::kForest, 10, 10));
  Observation obs = FireAhead();
  obs.p = {5, 10};
  Decision d = brain.Commit(obs, Move::kUp);
  EXPECT_EQ(d.move, Move::kStay);
  EXPECT_FALSE(d.drop);  // its own cell is healthy
  EXPECT_EQ(brain.tank(), 3);
  // Fire on its own cell: the clamped move (stay) drops there and spends a unit.
  obs.image = ImageFromRows({"...", ".F.", "..."});
  d = brain.Commit(obs, Move::kUpRight);
  EXPECT_EQ(d.move, Move::kRight);
  EXPECT_FALSE(d.drop);
  d = brain.Commit(obs, Move::kUp);
  EXPECT_EQ(d.move, Move::kStay);
  EXPECT_TRUE(d.drop);
  EXPECT_EQ(brain.tank(), 2);
  // Unbounded, the same command flies up.
  AgentBrain free(0, 3, RefillMode::kStation);
  EXPECT_EQ(free.Commit(FireAhead(), Move::kUp).move, Move::kUp);
}

TEST(Tank, UnlimitedCapacityNeverEmpties) {
  AgentBrain brain(0, 0, RefillMode::kStation);
  for (int i = 0; i < 100; ++i) {
    const Decision d = brain.Commit(FireAhead(), Move::kUp);
    EXPECT_TRUE(d.drop);
    EXPECT_FALSE(d.to_station);
  }
  EXPECT_TRUE(brain.unlimited());
}

TEST(Tank, NoDropOnHealthyOrBurntTarget) {
  AgentBrain brain(0, 3, RefillMode::kStation);
  Observation obs = FireAhead();
  obs.image = ImageFromRows({".B.", "...", "..."});
  EXPECT_FALSE(brain.Commit(obs, Move::kUp).drop);
  EXPECT_FALSE(brain.Commit(obs, Move::kRight).drop);
  EXPECT_EQ(brain.tank(), 3);
}

TEST(Tank, StationModeRefillsToCapacityAndResetsMemory) {
  AgentBrain brain(0, 2, RefillMode::kStation);
  Observation obs = FireAhead();
  obs.image = ImageFromRows({".F.", ".F.", "..."});
  EXPECT_TRUE(brain.Sense(obs).memory);
  EXPECT_FALSE(brain.Commit(obs, Move::kUp).to_station);
  EXPECT_EQ(brain.tank(), 1);
  const Decision last = brain.Commit(obs, Move::kUp);
  EXPECT_TRUE(last.drop);
  EXPECT_TRUE(last.to_station);
  EXPECT_TRUE(brain.needs_refill());
  EXPECT_FALSE(brain.memory());
  // Waiting for the grant: hovers.
  const Decision waiting = brain.Commit(obs, Move::kUp);
  EXPECT_EQ(waiting.move, Move::kStay);
  EXPECT_FALSE(waiting.drop);
  brain.Refill();
  EXPECT_EQ(brain.tank(), 2);
  EXPECT_FALSE(brain.needs_refill());
}

TEST(Tank, NeverModeParksTheEmptyAgentForGood) {
  AgentBrain brain(0, 1, RefillMode::kNever);
  const Decision last = brain.Commit(FireAhead(), Move::kUp);
  EXPECT_TRUE(last.to_station);
  EXPECT_TRUE(brain.parked());
  for (int i = 0; i < 10; ++i) {
    const Decision d = brain.Commit(FireAhead(), Move::kUp);
    EXPECT_EQ(d.move, Move::kStay);
    EXPECT_FALSE(d.drop);
    EXPECT_FALSE(d.to_station);
  }
}

TEST(Tank, LegacyModeReturnsToStationUntilItFindsFireThenIsUnlimited) {
  AgentBrain brain(0, 1, RefillMode::kLegacy);
  EXPECT_TRUE(brain.Commit(FireAhead(), Move::kUp).to_station);
  EXPECT_EQ(brain.tank(), 0);
  // Empty, not refilled: a move onto a healthy tree puts it back at the station.
  Observation calm = FireAhead();
  calm.image = ImageFromRows({"...", "...", "..."});
  for (int i = 0; i < 3; ++i) {
    const Decision d = brain.Commit(calm, Move::kUp);
    EXPECT_EQ(d.move, Move::kUp);
    EXPECT_FALSE(d.drop);
    EXPECT_TRUE(d.to_station);
  }
  // A move onto a burning tree dumps anyway and drives the tank negative ...
  const Decision dump = brain.Commit(FireAhead(), Move::kUp);
  EXPECT_TRUE(dump.drop);
  EXPECT_FALSE(dump.to_station);
  EXPECT_LT(brain.tank(), 0);
  // ... after which it never empties again.
  for (int i = 0; i < 50; ++i) {
    const Decision d = brain.Commit(FireAhead(), Move::kUp);
    EXPECT_TRUE(d.drop);
    EXPECT_FALSE(d.to_station);
  }
  EXPECT_TRUE(brain.unlimited());
}

TEST(Tank, EveryDumpCostsOneUnitEvenOnAnAlreadyTreatedTree) {
  // Two agents both dump on the same burning tree in the same interval: both pay.
  WorldConfig config;
  config.forest.height = config.forest.width = 5;
  config.fires = 1;  // centre cell (2, 2) = agent frame (3, 3)
  config.agents = 2;
  config.capacity = 5;
  config.starts = {{3, 4}, {3, 2}};  // above and below the fire
  World world(config, 1);
  AgentBrain a(0, 5, RefillMode::kStation);
  AgentBrain b(1, 5, RefillMode::kStation);
  Observation oa;
  oa.image = world.Camera(0);
  Observation ob;
  ob.image = world.Camera(1);
  const Decision da = a.Commit(oa, Move::kDown);
  const Decision db = b.Commit(ob, Move::kUp);
  EXPECT_TRUE(da.drop);
  EXPECT_TRUE(db.drop);
  EXPECT_EQ(a.tank(), 4);
  EXPECT_EQ(b.tank(), 4);
  world.Step(std::vector<Decision>{da, db});
  EXPECT_EQ(world.pose(0), (Vec2i{3, 3}));
  EXPECT_EQ(world.pose(1), (Vec2i{3, 3}));
  EXPECT_TRUE(world.forest().HasRetardant(2, 2));
}

TEST(RefillMode, ParsesTheThreeNamesAndRejectsOthers) {
  EXPECT_EQ(ParseRefillMode("station"), RefillMode::kStation);
  EXPECT_EQ(ParseRefillMode("never"), RefillMode::kNever);
  EXPECT_EQ(ParseRefillMode("legacy"), RefillMode::kLegacy);
  EXPECT_THROW(ParseRefillMode("sometimes"), Error);
}

}  // namespace
}  // namespace firefleet::core

namespace firefleet::core {
namespace {

// The all-pairs search gives every agent the answer of NearestAgent, ties to the lower id
// included: random fleets in small boxes (many equal distances and shared cells), 0..80 agents.
TEST(NearestAgents, EqualsTheOneByOneSearchIncludingTies) {
  Rng rng(7);
  NearestScratch scratch;
  std::vector<std::optional<Beacon>> out;
  int compared = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = static_cast<int>(rng.UniformInt(81));
    // Small boxes (ties, shared cells) and wide ones (big buckets, long ring searches).
    const int box = trial % 4 == 3 ? 1 + static_cast<int>(rng.UniformInt(5000))
                                   : 1 + static_cast<int>(rng.UniformInt(12));
    std::vector<Beacon> beacons(n);
    for (int i = 0; i < n; ++i) {
      // Ids in shuffled order, not equal to the index, as a relayed frame may hold them.
      beacons[i] = {(i * 37 + trial) % 1000,
                    {static_cast<int>(rng.UniformInt(box)) - box / 2,
                     static_cast<int>(rng.UniformInt(box)) - box / 2}};
    }
    NearestAgents(beacons, scratch, out);
    ASSERT_EQ(static_cast<int>(out.size()), n);
    for (int i = 0; i < n; ++i) {
      const std::optional<Beacon> want = NearestAgent(beacons[i].id, beacons[i].p, beacons);
      ASSERT_EQ(out[i].has_value(), want.has_value()) << "trial " << trial << " agent " << i;
      if (want) {
        EXPECT_EQ(out[i]->id, want->id) << "trial " << trial << " agent " << i;
        EXPECT_EQ(out[i]->p, want->p);
      }
      ++compared;
    }
  }
  EXPECT_GT(compared, 10000);
}

TEST(CellSet, AgreesWithAnOrderedSetThroughGrowthAndClears) {
  Rng rng(11);
  CellSet set;
  std::set<std::pair<int, int>> want;
  for (int round = 0; round < 300; ++round) {
    if (round % 7 == 0) {  // forget everything now and then, at every size
      set.Clear();
      want.clear();
    }
    const int inserts = static_cast<int>(rng.UniformInt(round % 50 == 49 ? 2000 : 40));
    for (int k = 0; k < inserts; ++k) {
      const Vec2i c{static_cast<int>(rng.UniformInt(60)) - 30, static_cast<int>(rng.UniformInt(60)) - 30};
      ASSERT_EQ(set.Insert(c), want.insert({c.x, c.y}).second) << "round " << round;
    }
    ASSERT_EQ(set.cells().size(), want.size());
    for (int k = 0; k < 50; ++k) {
      const Vec2i c{static_cast<int>(rng.UniformInt(64)) - 32, static_cast<int>(rng.UniformInt(64)) - 32};
      ASSERT_EQ(set.Contains(c), want.count({c.x, c.y}) == 1) << "round " << round;
    }
  }
}

TEST(BeaconGrid, NearQueriesFindExactlyTheBeaconsInReach) {
  Rng rng(5);
  BeaconGrid grid;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + static_cast<int>(rng.UniformInt(120));
    const int box = 1 + static_cast<int>(rng.UniformInt(trial % 3 == 0 ? 3000 : 60));
    std::vector<Beacon> beacons(n);
    for (int i = 0; i < n; ++i) {
      beacons[i] = {i, {static_cast<int>(rng.UniformInt(box)) - box / 3,
                        static_cast<int>(rng.UniformInt(box)) - box / 3}};
    }
    const int reach = static_cast<int>(rng.UniformInt(12));
    grid.Build(beacons, reach + 1);
    for (int q = 0; q < 20; ++q) {
      const Vec2i p{static_cast<int>(rng.UniformInt(box + 20)) - box / 3 - 10,
                    static_cast<int>(rng.UniformInt(box + 20)) - box / 3 - 10};
      std::vector<int> found;
      grid.ForEachNear(p, reach, [&](int i) { found.push_back(i); });
      std::sort(found.begin(), found.end());
      std::vector<int> want;
      for (int i = 0; i < n; ++i) {
        if (std::abs(beacons[i].p.x - p.x) <= reach && std::abs(beacons[i].p.y - p.y) <= reach) {
          want.push_back(i);
        }
      }
      ASSERT_EQ(found, want) << "trial " << trial;
    }
  }
}

TEST(ProposalCache, GivesClockwiseProposalsAnswersAcrossAlertsAndCollisions) {
  Rng rng(9);
  ProposalCache cache;
  const Vec2d alerts[3] = {{25.5, 25.5}, {10.0, 40.0}, {25.5, 25.5}};
  int checked = 0;
  for (const Vec2d q : alerts) {
    for (int k = 0; k < 3000; ++k) {
      // Positions 64 apart share a slot; a wide range makes them collide.
      const Vec2i p{static_cast<int>(rng.UniformInt(200)) - 70, static_cast<int>(rng.UniformInt(200)) - 70};
      ASSERT_EQ(cache.Get(p, q), ClockwiseProposal(p, q)) << p.x << " " << p.y;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 9000);
}

}  // namespace
}  // namespace firefleet::core
