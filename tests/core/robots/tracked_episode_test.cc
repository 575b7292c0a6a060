#include "runtime/core/robots/tracked_episode.h"

#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "runtime/core/check.h"
#include "runtime/core/learning/policy_factory.h"

namespace firefleet::core::robots {
namespace {

const char* const kPreset = FIREFLEET_SOURCE_ROOT "/deploy/arenas/robotarium.ini";

// SPEC-sized for the Robotarium: 4 agents on a 10 x 10 forest with a 2 x 2 fire.
WorldConfig SmallWorld() {
  WorldConfig c;
  c.forest.height = 10;
  c.forest.width = 10;
  c.fires = 2;
  c.agents = 4;
  c.u_limit = 2;
  c.start_mode = StartMode::kUniform;
  return c;
}

void ExpectNoViolations(const TrackedStats& s) {
  EXPECT_EQ(s.validity.collisions, 0);
  EXPECT_EQ(s.validity.boundary_violations, 0);
  EXPECT_EQ(s.validity.actuator_violations, 0);
  EXPECT_GE(s.validity.min_separation_m, 0.135);
}

TEST(RunTrackedEpisode, NoiseFreeUnicyclesEndWithTheDigestOfTheLatticeEpisode) {
  // The command of the issue: seeds 1-6, both policies, every move arrives.
  TrackedOptions options;
  options.arena = LoadArenaFile(kPreset);
  const WorldConfig config = SmallWorld();
  for (const char* name : {"heuristic", "madqn"}) {
    std::unique_ptr<Policy> policy = MakePolicy(name);
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      const EpisodeResult lattice = RunEpisode(config, seed, policy.get());
      TrackedStats stats;
      const EpisodeResult tracked = RunTrackedEpisode(config, seed, policy.get(), options, &stats);
      EXPECT_EQ(stats.arrival_timeouts, 0) << name << " seed " << seed;
      EXPECT_EQ(tracked.forest_digest, lattice.forest_digest) << name << " seed " << seed;
      EXPECT_EQ(tracked.tau_final, lattice.tau_final) << name << " seed " << seed;
      EXPECT_EQ(stats.goals_outside, 0) << name << " seed " << seed;
      ExpectNoViolations(stats);
      EXPECT_EQ(static_cast<std::int64_t>(stats.step_time_s.size()), tracked.tau_final);
      ASSERT_EQ(stats.distance_m.size(), 4u);
      for (const double d : stats.distance_m) EXPECT_GT(d, 0.0);
      EXPECT_GT(stats.sim_time_s, 0.0);
    }
  }
}

TEST(RunTrackedEpisode, EveryEpisodeOfFortySeedsEndsWithTheLatticeDigest) {
  // Fires 1 (the crowded one-cell fire) and 2, both policies, seeds 101-140: every reachable
  // step arrives (crowded cells included: the slots, the parking headings and the turn-taking of
  // StepGoal), so every digest is the lattice one.
  TrackedOptions options;
  options.arena = LoadArenaFile(kPreset);
  for (const int fires : {1, 2}) {
    WorldConfig config = SmallWorld();
    config.fires = fires;
    for (const char* name : {"heuristic", "madqn"}) {
      std::unique_ptr<Policy> policy = MakePolicy(name);
      for (std::uint64_t seed = 101; seed < 141; ++seed) {
        TrackedStats stats;
        const EpisodeResult tracked =
            RunTrackedEpisode(config, seed, policy.get(), options, &stats);
        ExpectNoViolations(stats);
        EXPECT_EQ(stats.arrival_timeouts, stats.goals_outside)
            << name << " fires " << fires << " seed " << seed;
        EXPECT_EQ(tracked.forest_digest, RunEpisode(config, seed, policy.get()).forest_digest)
            << name << " fires " << fires << " seed " << seed;
      }
    }
  }
}

// --bounds rim is the lattice the arena shows: with it no robot is sent off the floor (the
// robotarium model sends some without it), every step arrives and the digest is the lattice
// episode's with the same bounds.
TEST(RunTrackedEpisode, WithRimBoundsNoGoalIsOutsideTheArena) {
  TrackedOptions options;
  options.arena = LoadArenaFile(kPreset);
  const std::string robotarium = FIREFLEET_SOURCE_ROOT "/models/madqn_robotarium.ffm";
  for (const char* name : {"heuristic", "madqn"}) {
    std::unique_ptr<Policy> policy =
        MakePolicy(name, name == std::string("madqn") ? robotarium : "");
    std::int64_t unbounded_outside = 0;
    for (const int fires : {1, 2}) {
      WorldConfig config = SmallWorld();
      config.fires = fires;
      for (std::uint64_t seed = 101; seed < 121; ++seed) {
        TrackedStats free;
        RunTrackedEpisode(config, seed, policy.get(), options, &free);
        unbounded_outside += free.goals_outside;
        WorldConfig bounded = config;
        bounded.bounds = Bounds::kRim;
        TrackedStats stats;
        const EpisodeResult tracked =
            RunTrackedEpisode(bounded, seed, policy.get(), options, &stats);
        EXPECT_EQ(stats.goals_outside, 0) << name << " fires " << fires << " seed " << seed;
        EXPECT_EQ(stats.arrival_timeouts, 0) << name << " fires " << fires << " seed " << seed;
        ExpectNoViolations(stats);
        EXPECT_EQ(tracked.forest_digest, RunEpisode(bounded, seed, policy.get()).forest_digest)
            << name << " fires " << fires << " seed " << seed;
      }
    }
    if (name == std::string("madqn")) {
      EXPECT_GT(unbounded_outside, 0);
    }
  }
}

TEST(RunTrackedEpisode, TheLatticeVehicleTakesOneControlStepPerMove) {
  TrackedOptions options;
  options.arena = LoadArenaFile(kPreset);
  options.vehicle = VehicleKind::kLattice;
  std::unique_ptr<Policy> policy = MakePolicy("heuristic");
  const EpisodeResult lattice = RunEpisode(SmallWorld(), 3, policy.get());
  TrackedStats stats;
  const EpisodeResult tracked = RunTrackedEpisode(SmallWorld(), 3, policy.get(), options, &stats);
  EXPECT_EQ(tracked.forest_digest, lattice.forest_digest);
  for (const double t : stats.step_time_s) {
    EXPECT_LE(t, options.arena.vehicle.control_period_s + 1e-12);
  }
}

TEST(RunTrackedEpisode, ANoisyRunCompletesWithoutViolations) {
  TrackedOptions options;
  options.arena = LoadArenaFile(kPreset);
  options.noise = {.actuation_v = 0.005,
                   .actuation_omega = 0.05,
                   .pose_xy = 0.001,
                   .pose_theta = 0.005,
                   .seed = 11};
  std::unique_ptr<Policy> policy = MakePolicy("heuristic");
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    TrackedStats stats;
    TrackedTrace trace;
    const EpisodeResult r =
        RunTrackedEpisode(SmallWorld(), seed, policy.get(), options, &stats, &trace, 10);
    EXPECT_FALSE(r.truncated);
    EXPECT_EQ(r.on_fire, 0);
    ExpectNoViolations(stats);
    EXPECT_FALSE(trace.poses.empty());
    EXPECT_EQ(trace.poses.size(), trace.time_s.size());
  }
}

TEST(RunTrackedEpisode, AStartCellOutsideTheArenaIsRejected) {
  TrackedOptions options;
  options.arena = LoadArenaFile(kPreset);
  WorldConfig config = SmallWorld();
  config.starts = {{1, 1}, {2, 2}, {3, 3}, {5, 13}};  // y = 13 is beyond the floor
  std::unique_ptr<Policy> policy = MakePolicy("heuristic");
  TrackedStats stats;
  EXPECT_THROW(RunTrackedEpisode(config, 1, policy.get(), options, &stats), Error);
}

TEST(RunTrackedEpisode, AGoalOutsideTheArenaTimesOutAndIsCounted) {
  // With a capacity of 1 the agent's first drop sends it to the station, which is placed
  // beyond the top wall: that flight cannot arrive.
  TrackedOptions options;
  options.arena = LoadArenaFile(kPreset);
  options.arena.arrival_timeout_s = 2.0;
  WorldConfig config = SmallWorld();
  config.agents = 1;
  config.station = {5, 12};  // the refill flight goes to a cell beyond the top wall
  config.capacity = 1;
  config.starts = {{5, 5}};
  std::unique_ptr<Policy> policy = MakePolicy("heuristic");
  TrackedStats stats;
  const EpisodeResult r = RunTrackedEpisode(config, 2, policy.get(), options, &stats);
  EXPECT_GT(stats.goals_outside, 0);
  EXPECT_GE(stats.arrival_timeouts, stats.goals_outside);
  EXPECT_GT(r.tau_final, 0);
  ExpectNoViolations(stats);
}

}  // namespace
}  // namespace firefleet::core::robots
