// The world side: clock, simultaneous moves, starts, station returns, validation.
#include <gtest/gtest.h>

#include <set>

#include "runtime/core/check.h"
#include "runtime/core/policy.h"
#include "runtime/core/simulator.h"
#include "runtime/core/world.h"
#include "tests/core/test_util.h"

namespace firefleet::core {
namespace {

TEST(World, FirstModelUpdateComesAfterULimitAgentSteps) {
  WorldConfig config;
  config.agents = 2;
  config.u_limit = 6;
  World world(config, 5);
  const std::vector<Decision> hover(2);
  for (int k = 1; k < 6; ++k) {
    EXPECT_FALSE(world.Step(hover));
    EXPECT_EQ(world.t(), 0);
  }
  EXPECT_TRUE(world.Step(hover));
  EXPECT_EQ(world.t(), 1);
  EXPECT_EQ(world.tau(), 6);
}

TEST(World, ReferenceStartsUseTheThreeCentresPlusMinusEight) {
  Rng rng(11);
  std::set<int> xs;
  for (int i = 0; i < 20000; ++i) {
    const Vec2i p = ReferenceStart(rng);
    ASSERT_GE(p.x, 0);
    ASSERT_LE(p.x, 48);
    ASSERT_GE(p.y, 0);
    ASSERT_LE(p.y, 48);
    xs.insert(p.x);
  }
  EXPECT_EQ(xs.size(), 49u);  // 0..48 all reachable (the three ranges touch at 16 and 32)
}

TEST(World, AgentsMayLeaveTheForest) {
  WorldConfig config;
  config.forest.height = config.forest.width = 5;
  config.fires = 1;
  config.agents = 1;
  config.starts = {{1, 1}};
  World world(config, 0);
  Decision d;
  d.move = Move::kDownLeft;
  for (int i = 0; i < 3; ++i) world.Step(std::vector<Decision>{d});
  EXPECT_EQ(world.pose(0), (Vec2i{-2, -2}));
  const Image img = world.Camera(0);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(img.pixels[i], Tree::kHealthy);
}

TEST(World, ToStationPutsTheAgentOnTheStationCell) {
  WorldConfig config;
  config.agents = 1;
  config.station = {7, 3};
  config.starts = {{30, 30}};
  World world(config, 0);
  Decision d;
  d.move = Move::kUp;
  d.to_station = true;
  world.Step(std::vector<Decision>{d});
  EXPECT_EQ(world.pose(0), (Vec2i{7, 3}));
}

TEST(Simulation, AgentsDecideFromTheSamePreMoveSnapshot) {
  // Agent 1 must yield to agent 0. Agent 0 stands where agent 1 wants to go; agent 0 moves
  // away in the same step, but agent 1 decided from the snapshot and stays.
  WorldConfig config;
  config.agents = 2;
  config.starts = {{25, 41}, {25, 40}};  // agent 1 directly below agent 0, above the fire
  Simulation sim(config, 3);
  const std::vector<Observation>& obs = sim.Sense();
  EXPECT_EQ(obs[1].nearest->id, 0);
  EXPECT_EQ(obs[0].nearest->id, 1);
  // Neither has seen fire yet: approach (down, toward the fire) for both.
  EXPECT_FALSE(obs[0].memory);
  EXPECT_EQ(ApproachMove(obs[0].p, obs[0].q_fire), Move::kDown);
  std::vector<Move> moves = {Move::kDown, Move::kDown};
  sim.Act(moves);
  // Moves are simultaneous: both moved down, agent 0 onto agent 1's old cell.
  EXPECT_EQ(sim.world().pose(0), (Vec2i{25, 40}));
  EXPECT_EQ(sim.world().pose(1), (Vec2i{25, 39}));
}

TEST(Simulation, SameOptionsAndSeedGiveTheSameEpisode) {
  WorldConfig config;
  config.agents = 10;
  HeuristicPolicy policy;
  const EpisodeResult a = RunEpisode(config, 77, &policy);
  const EpisodeResult b = RunEpisode(config, 77, &policy);
  const EpisodeResult c = RunEpisode(config, 78, &policy);
  EXPECT_EQ(a.forest_digest, b.forest_digest);
  EXPECT_EQ(a.t_final, b.t_final);
  EXPECT_EQ(a.tau_final, b.tau_final);
  EXPECT_NE(a.forest_digest, c.forest_digest);
  EXPECT_EQ(a.tau_final, static_cast<std::int64_t>(a.t_final) * config.u_limit);
  EXPECT_EQ(a.on_fire, 0);
}

// Steps `sim` with the heuristic until the episode ends, calling `after_step()` after each step.
template <typename AfterStep>
void RunHeuristic(Simulation& sim, AfterStep after_step) {
  HeuristicPolicy policy;
  MoveChooser chooser;
  std::vector<Move> moves;
  while (!sim.Done()) {
    chooser.Choose(sim.Sense(), policy, moves);
    sim.Act(moves);
    after_step();
  }
}

TEST(Simulation, StationModeAgentsComeBackFull) {
  WorldConfig config;
  config.agents = 10;
  config.capacity = 2;
  config.refill = RefillMode::kStation;
  Simulation sim(config, 4);
  bool saw_return = false;
  RunHeuristic(sim, [&] {
    for (const AgentBrain& b : sim.brains()) {
      ASSERT_GE(b.tank(), 1);  // refilled at once, never observed empty
      ASSERT_LE(b.tank(), 2);
      if (sim.world().pose(b.id()) == config.station && !b.memory()) saw_return = true;
    }
  });
  EXPECT_TRUE(saw_return);
}

TEST(Simulation, NeverModeEmptiesTheTeamOverTime) {
  WorldConfig config;
  config.agents = 10;
  config.capacity = 1;
  config.refill = RefillMode::kNever;
  Simulation sim(config, 4);
  RunHeuristic(sim, [] {});
  int parked = 0;
  for (const AgentBrain& b : sim.brains()) {
    if (b.parked()) {
      ++parked;
      EXPECT_EQ(sim.world().pose(b.id()), config.station);
    }
  }
  EXPECT_GT(parked, 0);
}

TEST(Simulation, LimitedCapacityHurtsTheTeam) {
  // 200 episodes each: capacity 1 with no refill must do clearly worse than unlimited.
  WorldConfig unlimited;
  unlimited.agents = 10;
  WorldConfig starved = unlimited;
  starved.capacity = 1;
  starved.refill = RefillMode::kNever;
  HeuristicPolicy policy;
  double f_unlimited = 0.0;
  double f_starved = 0.0;
  for (int s = 0; s < 200; ++s) {
    f_unlimited += RunEpisode(unlimited, s, &policy).f;
    f_starved += RunEpisode(starved, s, &policy).f;
  }
  EXPECT_GT(f_unlimited / 200, f_starved / 200 + 0.1);
}

TEST(Simulation, TLimitCapsTheEpisode) {
  WorldConfig config;
  config.agents = 0;
  config.t_limit = 10;
  const EpisodeResult r = RunEpisode(config, 1, nullptr);
  EXPECT_EQ(r.t_final, 10);
  EXPECT_TRUE(r.truncated);
}

// --bounds rim and forest: no heuristic agent ever stands outside the frame. In the hardware
// worlds the heuristic stays on the forest anyway; around a fire in a corner it circles out of
// the forest without bounds (so there the bounds change the episodes).
TEST(Bounds, HeuristicAgentsNeverLeaveTheFrame) {
  HeuristicPolicy heuristic;
  for (const Bounds bounds : {Bounds::kRim, Bounds::kForest}) {
    for (const int fires : {1, 2, 3}) {
      const testing::BoundsCheck check =
          testing::CheckBounds(testing::HardwareWorld(fires, bounds), 150, heuristic);
      EXPECT_EQ(check.outside, 0) << BoundsName(bounds) << " fires " << fires;
      EXPECT_EQ(check.mismatches, 0) << BoundsName(bounds) << " fires " << fires;
    }
    WorldConfig corner = testing::HardwareWorld(1, bounds);
    corner.initial_fire = {{0, 0}, {0, 1}, {1, 0}, {1, 1}};  // the top-left corner
    const testing::BoundsCheck check = testing::CheckBounds(corner, 150, heuristic);
    EXPECT_EQ(check.outside, 0) << BoundsName(bounds) << " corner fire";
    EXPECT_EQ(check.mismatches, 0) << BoundsName(bounds) << " corner fire";
    EXPECT_GT(check.unbounded, 0) << BoundsName(bounds) << " corner fire";
  }
}

TEST(WorldConfig, RejectsBadValues) {
  auto bad = [](auto mutate) {
    WorldConfig c;
    mutate(c);
    EXPECT_THROW(c.Validate(), Error);
  };
  bad([](WorldConfig& c) { c.agents = -1; });
  bad([](WorldConfig& c) { c.capacity = -2; });
  bad([](WorldConfig& c) { c.u_limit = 0; });
  bad([](WorldConfig& c) { c.fires = 51; });
  bad([](WorldConfig& c) { c.fires = 0; });
  bad([](WorldConfig& c) { c.camera_h = 4; });
  bad([](WorldConfig& c) { c.forest.p_spread = -0.1; });
  bad([](WorldConfig& c) { c.starts = {{1, 1}}; });  // 1 start for 10 agents
  EXPECT_THROW(ParseRefillMode("station "), Error);
}

}  // namespace
}  // namespace firefleet::core

namespace firefleet::core {
namespace {

// The heuristic never reads the interval memory of heard beacons, so RunEpisode skips it
// (Policy::needs_interval_memory): stepping with and without it gives the same episode.
TEST(IntervalMemory, TheHeuristicPlaysTheSameEpisodeWithoutIt) {
  HeuristicPolicy heuristic;
  EXPECT_FALSE(heuristic.needs_interval_memory());
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    WorldConfig c;
    c.forest.height = c.forest.width = 30;
    c.fires = 3;
    c.agents = 20;
    c.capacity = 5;
    c.refill = RefillMode::kLegacy;
    Simulation with(c, seed);
    Simulation without(c, seed);
    MoveChooser a;
    MoveChooser b;
    std::vector<Move> ma;
    std::vector<Move> mb;
    int steps = 0;
    while (!with.Done()) {
      a.Choose(with.Sense(true), heuristic, ma);
      b.Choose(without.Sense(false), heuristic, mb);
      ASSERT_EQ(ma, mb) << "seed " << seed << " step " << steps;
      with.Act(ma);
      without.Act(mb);
      ++steps;
    }
    EXPECT_TRUE(without.Done());
    EXPECT_EQ(with.Result().forest_digest, without.Result().forest_digest);
    EXPECT_EQ(RunEpisode(c, seed, &heuristic).forest_digest, with.Result().forest_digest);
    EXPECT_GT(steps, 10);
  }
}

// Simulation::Sense hands each brain of a large fleet only the beacons in reach (a grid); the
// treated cells are those of brains that heard every beacon of the step.
TEST(IntervalMemory, LargeFleetsRememberWhatEveryBeaconWouldGive) {
  HeuristicPolicy heuristic;
  for (const int agents : {40, 120}) {
    WorldConfig c;
    c.agents = agents;
    c.capacity = 8;
    c.refill = RefillMode::kLegacy;
    Simulation sim(c, 3);
    std::vector<AgentBrain> brains;
    for (int k = 0; k < agents; ++k) brains.emplace_back(k, c.capacity, c.refill, c.u_limit);
    MoveChooser chooser;
    std::vector<Move> moves;
    int marked = 0;
    while (!sim.Done()) {
      const std::vector<Observation>& obs = sim.Sense(true);
      std::vector<Beacon> all;
      for (int k = 0; k < agents; ++k) all.push_back({k, obs[k].p});
      for (int k = 0; k < agents; ++k) {
        // The reference brains follow the simulated ones' tanks through the same observations.
        Observation o = obs[k];
        const Observation want = brains[k].Sense(o, all);
        ASSERT_EQ(obs[k].treated, want.treated) << agents << " agents, agent " << k;
        marked += obs[k].treated != 0;
      }
      chooser.Choose(obs, heuristic, moves);
      for (int k = 0; k < agents; ++k) brains[k].Commit(obs[k], moves[k]);
      sim.Act(moves);
    }
    EXPECT_GT(marked, 100);
  }
}

}  // namespace
}  // namespace firefleet::core
