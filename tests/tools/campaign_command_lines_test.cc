// The campaign starts its processes with the world its in-process reference runs: every world
// option the campaign takes reaches fire_server and the agents (`campaign --beta 0.95` once
// ran the processes with beta 0.9048).
#include "tools/campaign_command_lines.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace firefleet::tools {
namespace {

// The campaign's world options, parsed and finished as RunCampaign does.
cli::CommonOptions CampaignWorld(const std::vector<std::string>& args) {
  cli::CommonOptions o;
  cli::po::options_description desc;
  cli::AddWorldOptions(desc, o);
  cli::ParseArgs(args, desc);
  cli::FinishWorldOptions(o);
  return o;
}

const std::vector<std::string> kEveryWorldOption = {
    "--forest", "20",        "--fires",   "2",      "--agents",     "5",
    "--capacity", "4",       "--refill",  "legacy", "--p-spread",   "0.3",
    "--beta", "0.95",        "--delta-beta", "0.4", "--u-limit",    "3",
    "--station-x", "2",      "--station-y", "7",    "--t-limit",    "9",
    "--starts", "uniform",   "--seed",    "11",     "--bounds",     "rim"};

// fire_server's command line as fire_server parses and finishes it.
cli::FireServerCommandLine AsFireServerSeesIt(const cli::FireServerCommandLine& server) {
  cli::FireServerCommandLine parsed = cli::Parse<cli::FireServerCommandLine>(cli::ToArgs(server));
  cli::FinishWorldOptions(parsed.world);
  return parsed;
}

TEST(CampaignCommandLines, FireServerRunsTheReferenceWorld) {
  const cli::CommonOptions world = CampaignWorld(kEveryWorldOption);
  const CellCommandLines lines = MakeCellCommandLines(world, {.seed = 3});
  const core::WorldConfig ref = CellWorld(world, -1);
  const cli::FireServerCommandLine server = AsFireServerSeesIt(lines.server);
  const core::WorldConfig& w = server.world.world;
  EXPECT_EQ(w.forest.height, ref.forest.height);
  EXPECT_EQ(w.forest.width, ref.forest.width);
  EXPECT_EQ(w.fires, ref.fires);
  EXPECT_EQ(w.agents, ref.agents);
  EXPECT_EQ(w.capacity, ref.capacity);
  EXPECT_EQ(w.refill, ref.refill);
  EXPECT_EQ(w.forest.p_spread, ref.forest.p_spread);
  EXPECT_EQ(w.forest.beta, 0.95);
  EXPECT_EQ(w.forest.beta, ref.forest.beta);
  EXPECT_EQ(w.forest.delta_beta, ref.forest.delta_beta);
  EXPECT_EQ(w.u_limit, ref.u_limit);
  EXPECT_EQ(w.station.x, ref.station.x);
  EXPECT_EQ(w.station.y, ref.station.y);
  EXPECT_EQ(w.t_limit, ref.t_limit);
  EXPECT_EQ(w.start_mode, ref.start_mode);
  EXPECT_EQ(w.bounds, core::Bounds::kRim);
  EXPECT_EQ(w.bounds, ref.bounds);
  EXPECT_EQ(server.world.policy, world.policy);
  EXPECT_EQ(server.world.seed, 3);  // the cell's seed, not the campaign's --seed
}

TEST(CampaignCommandLines, AgentsGetTheWorldTheyNeed) {
  const cli::CommonOptions world = CampaignWorld(kEveryWorldOption);
  const CellCommandLines lines = MakeCellCommandLines(world, {.seed = 3, .domain = 77});
  ASSERT_EQ(lines.agents.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    const cli::UavAgentCommandLine a =
        cli::Parse<cli::UavAgentCommandLine>(cli::ToArgs(lines.agents[k]));
    EXPECT_EQ(a.id, k);
    EXPECT_EQ(a.world.world.agents, 5);
    EXPECT_EQ(a.world.world.capacity, 4);
    EXPECT_EQ(a.world.world.u_limit, 3);
    EXPECT_EQ(a.world.refill, "legacy");
    EXPECT_EQ(a.world.bounds, "rim");
    EXPECT_EQ(a.world.world.forest.height, 20);
    EXPECT_EQ(a.world.station_x, 2);
    EXPECT_EQ(a.world.station_y, 7);
    EXPECT_EQ(a.world.policy, "heuristic");
    EXPECT_EQ(a.dds.domain_id, 77);
  }
  const cli::BaseStationCommandLine s =
      cli::Parse<cli::BaseStationCommandLine>(cli::ToArgs(lines.station));
  EXPECT_EQ(s.world.station_x, 2);
  EXPECT_EQ(s.world.station_y, 7);
  EXPECT_EQ(s.capacity, 4);
  EXPECT_EQ(s.dds.domain_id, 77);
}

TEST(CampaignCommandLines, TheCellsCapacityReachesEveryProcessAndTheReference) {
  const cli::CommonOptions world = CampaignWorld({"--forest", "20", "--fires", "2"});
  const CellCommandLines lines = MakeCellCommandLines(world, {.seed = 1, .capacity = 10});
  EXPECT_EQ(CellWorld(world, 10).capacity, 10);
  EXPECT_EQ(AsFireServerSeesIt(lines.server).world.world.capacity, 10);
  for (const cli::UavAgentCommandLine& a : lines.agents) EXPECT_EQ(a.world.world.capacity, 10);
  EXPECT_EQ(lines.station.capacity, 10);
}

TEST(CampaignCommandLines, ServerSettingsReachFireServer) {
  const cli::CommonOptions world = CampaignWorld({"--forest", "20", "--fires", "2"});
  const CellCommandLines lines =
      MakeCellCommandLines(world, {.seed = 1,
                                   .domain = 91,
                                   .radio = "direct",
                                   .tau_period_ms = 100,
                                   .checkpoint = "/tmp/cell/world.ffwc",
                                   .json = "/tmp/cell/server.json"});
  const cli::FireServerCommandLine s = AsFireServerSeesIt(lines.server);
  EXPECT_EQ(s.dds.domain_id, 91);
  EXPECT_EQ(s.radio, "direct");
  EXPECT_EQ(s.tau_period_ms, 100);
  EXPECT_EQ(s.radio_wait_ms, 30);  // paced 100 ms: the agents wait 40 ms, the relay 3/4 of it
  EXPECT_EQ(s.checkpoint, "/tmp/cell/world.ffwc");
  EXPECT_EQ(s.world.json, "/tmp/cell/server.json");
}

}  // namespace
}  // namespace firefleet::tools
