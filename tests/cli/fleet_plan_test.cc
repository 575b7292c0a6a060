// The fleet plan: the waits DeriveTimings gives (the numbers launch and the campaign ran with
// before they shared it) and where PlanFleet puts them and the deployment's settings.
#include "runtime/cli/fleet_plan.h"

#include <string>

#include <gtest/gtest.h>

namespace firefleet::cli {
namespace {

TEST(DeriveTimings, ADeploymentsWaitsGrowWithTheFleetWhenBeaconsGoDirect) {
  const FleetTimings fused = DeriveTimings({.agents = 10, .radio = "fused"});
  EXPECT_EQ(fused.resend_ms, 50);
  EXPECT_EQ(fused.beacon_wait_ms, 650);
  EXPECT_EQ(fused.radio_wait_ms, 500);
  EXPECT_EQ(fused.refill_wait_ms, 500);
  EXPECT_EQ(fused.peer_timeout_ms, 2600);
  EXPECT_EQ(fused.command_timeout_ms, 3300);
  EXPECT_EQ(fused.agent_timeout_ms, 4300);
  const FleetTimings direct = DeriveTimings({.agents = 100, .radio = "direct"});
  EXPECT_EQ(direct.resend_ms, 450);
  EXPECT_EQ(direct.beacon_wait_ms, 500 + 3 * 450 + 10 * 50);
  EXPECT_EQ(direct.command_timeout_ms, 2 * (direct.beacon_wait_ms + 500) + 1000);
}

TEST(DeriveTimings, GivenWaitsWin) {
  const FleetTimings t = DeriveTimings(
      {.agents = 10, .beacon_wait_ms = 300, .command_timeout_ms = 1200, .join_timeout_ms = 9000});
  EXPECT_EQ(t.beacon_wait_ms, 300);
  EXPECT_EQ(t.radio_wait_ms, 150);
  EXPECT_EQ(t.command_timeout_ms, 1200);
  EXPECT_EQ(t.agent_timeout_ms, 2200);
  EXPECT_EQ(t.join_timeout_ms, 9000);
}

TEST(DeriveTimings, AFaultStudyWaitsLongAndFitsItsBeaconWaitInAPacedStep) {
  const FleetTimings lock_step = DeriveTimings({.agents = 10, .radio = "relay", .faults = true});
  EXPECT_EQ(lock_step.beacon_wait_ms, 1000);
  EXPECT_EQ(lock_step.radio_wait_ms, 850);
  EXPECT_EQ(lock_step.resend_ms, 50);
  EXPECT_EQ(lock_step.refill_wait_ms, 1000);
  EXPECT_EQ(lock_step.peer_timeout_ms, 12000);
  EXPECT_EQ(lock_step.command_timeout_ms, 5000);
  EXPECT_EQ(lock_step.agent_timeout_ms, 10000);
  const FleetTimings paced =
      DeriveTimings({.agents = 10, .tau_period_ms = 100, .faults = true, .capped_radio = true});
  EXPECT_EQ(paced.beacon_wait_ms, 40);
  EXPECT_EQ(paced.radio_wait_ms, 30);
  EXPECT_EQ(paced.resend_ms, 400);
}

TEST(DeriveTimings, AnUnknownRadioIsAnError) {
  EXPECT_ANY_THROW(DeriveTimings({.radio = "smoke"}));
}

TEST(PlanFleet, EveryProcessGetsItsWaitsAndTheDeploymentsSettings) {
  CommonOptions world;
  world.world.agents = 3;
  world.world.capacity = 4;
  world.seed = 9;
  FinishWorldOptions(world);
  const FleetTimings t = DeriveTimings({.agents = 3, .radio = "relay", .tau_period_ms = 50});
  FleetSettings s;
  s.radio = "relay";
  s.tau_period_ms = 50;
  s.dds.domain_id = 42;
  s.result_json = "/tmp/run/server.json";
  s.events_dir = "/tmp/run";
  s.stock = 7;
  const FleetPlan plan = PlanFleet(world, t, s);
  EXPECT_EQ(plan.server.world.seed, 9);
  EXPECT_EQ(plan.server.world.json, "/tmp/run/server.json");
  EXPECT_EQ(plan.server.radio_wait_ms, t.radio_wait_ms);
  EXPECT_EQ(plan.server.command_timeout_ms, t.command_timeout_ms);
  EXPECT_EQ(plan.server.tau_period_ms, 50);
  EXPECT_EQ(plan.server.poses, "lattice");
  EXPECT_EQ(plan.server.events, "/tmp/run/fire_server.events.jsonl");
  EXPECT_EQ(plan.station.capacity, 4) << "a grant fills the tank";
  EXPECT_EQ(plan.station.stock, 7);
  EXPECT_EQ(plan.station.dds.domain_id, 42);
  ASSERT_EQ(plan.agents.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    const UavAgentCommandLine& a = plan.agents[k];
    EXPECT_EQ(a.id, k);
    EXPECT_EQ(a.radio, "relay");
    EXPECT_TRUE(a.paced);
    EXPECT_EQ(a.beacon_wait_ms, t.beacon_wait_ms);
    EXPECT_EQ(a.resend_ms, t.resend_ms);
    EXPECT_EQ(a.peer_timeout_ms, t.peer_timeout_ms);
    EXPECT_EQ(a.dds.domain_id, 42);
    EXPECT_EQ(a.events, "/tmp/run/uav_agent_" + std::to_string(k) + ".events.jsonl");
    // The world side is AgentCommandLine's, unchanged.
    UavAgentCommandLine world_side = AgentCommandLine(world, k);
    world_side.radio = a.radio;
    world_side.beacon_wait_ms = a.beacon_wait_ms;
    world_side.resend_ms = a.resend_ms;
    world_side.peer_timeout_ms = a.peer_timeout_ms;
    world_side.refill_wait_ms = a.refill_wait_ms;
    world_side.join_timeout_ms = a.join_timeout_ms;
    world_side.paced = a.paced;
    world_side.dds = a.dds;
    world_side.events = a.events;
    EXPECT_EQ(world_side, a);
  }
}

TEST(PlanFleet, ARobotFleetIsTrackedAndEveryRobotDrivesTheArena) {
  CommonOptions world;
  world.world.agents = 2;
  FinishWorldOptions(world);
  FleetSettings s;
  s.robots = {.vehicle = "unicycle", .arena = "/a/arena.ini", .time_scale = 0.0,
              .arrival_timeout_s = 3.0, .noise_seed = 5};
  const FleetPlan plan = PlanFleet(world, FleetTimings{}, s);
  EXPECT_EQ(plan.server.poses, "tracked");
  EXPECT_EQ(plan.server.arena, "/a/arena.ini");
  EXPECT_EQ(plan.server.arrival_timeout_s, 3.0);
  for (const UavAgentCommandLine& a : plan.agents) {
    EXPECT_EQ(a.vehicle, "unicycle");
    EXPECT_EQ(a.arena, "/a/arena.ini");
    EXPECT_EQ(a.time_scale, 0.0);
    EXPECT_EQ(a.noise_seed, 5u);
  }
}

}  // namespace
}  // namespace firefleet::cli
