// fire_server killed with SIGKILL mid-episode and restarted from its world checkpoint: the
// agents hover while the world is gone, replay the steps after the last model update from
// their own step snapshots, and the episode ends with the digest of the uninterrupted run.
// Real binaries, private network namespace (tests/dds/in_netns.sh), domain 221.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/cli/fleet_plan.h"
#include "runtime/core/checkpoint.h"
#include "runtime/core/policy.h"
#include "runtime/core/simulator.h"
#include "tests/dds/process_test_util.h"

namespace firefleet {
namespace {

using testing::BinDir;
using testing::Process;
using Clock = std::chrono::steady_clock;

constexpr int kAgents = 4;
constexpr int kSeed = 1;
constexpr int kDomain = 221;

core::EpisodeResult Uninterrupted() {
  core::WorldConfig c;
  c.forest.height = c.forest.width = 20;
  c.fires = 2;
  c.agents = kAgents;
  core::HeuristicPolicy policy;
  return core::RunEpisode(c, kSeed, &policy);
}

// The fleet (runtime/cli/fleet_plan.h) that writes `checkpoint` and its result to `json`.
// `tau_period_ms` > 0: paced, with short beacon waits (agents 40 ms, relay 30 ms).
cli::FleetPlan Plan(const std::string& checkpoint = "", const std::string& json = "",
                    int tau_period_ms = 0) {
  cli::CommonOptions world;
  world.world.forest.height = 20;
  world.world.fires = 2;
  world.world.agents = kAgents;
  world.seed = kSeed;
  cli::FinishWorldOptions(world);
  cli::FleetTimings t;
  // The agents wait 1000 ms for beacons; the relay almost as long (as launch sets it).
  t.beacon_wait_ms = tau_period_ms > 0 ? 40 : 1000;
  t.radio_wait_ms = tau_period_ms > 0 ? 30 : 850;
  t.peer_timeout_ms = 10000;
  t.command_timeout_ms = 4000;
  t.agent_timeout_ms = 8000;
  t.join_timeout_ms = 30000;
  cli::FleetSettings s;
  s.tau_period_ms = tau_period_ms;
  s.dds.domain_id = kDomain;
  s.result_json = json;
  s.checkpoint = checkpoint;
  return cli::PlanFleet(world, t, s);
}

std::vector<std::string> ServerArgs(const std::string& checkpoint, const std::string& json,
                                    int tau_period_ms = 0) {
  return cli::Argv(BinDir() + "/fire_server", Plan(checkpoint, json, tau_period_ms).server);
}

std::vector<std::unique_ptr<Process>> StartAgents(const std::string& dir, int tau_period_ms = 0) {
  std::vector<std::unique_ptr<Process>> agents;
  for (const cli::UavAgentCommandLine& a : Plan("", "", tau_period_ms).agents) {
    agents.push_back(std::make_unique<Process>(cli::Argv(BinDir() + "/uav_agent", a),
                                               dir + "/agent" + std::to_string(a.id) + ".log"));
  }
  return agents;
}

std::vector<std::string> StationArgs() {
  return cli::Argv(BinDir() + "/base_station", Plan().station);
}

// The checkpoint's model-update count, or -1 while there is none.
int CheckpointT(const std::string& path) {
  if (!std::filesystem::exists(path)) return -1;
  return core::LoadCheckpointFile(path).t;
}

// Polls until the server has checkpointed model update `t` (or it exits, or `seconds` pass);
// returns the update reached.
int WaitForCheckpoint(const std::string& checkpoint, int t, int seconds, Process& server) {
  const auto deadline = Clock::now() + std::chrono::seconds(seconds);
  while (CheckpointT(checkpoint) < t && Clock::now() < deadline && server.running()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return CheckpointT(checkpoint);
}

TEST(ServerRestart, KilledServerResumesFromCheckpointAndTheDigestMatches) {
  // UDP on loopback, no shared memory: with the SHM transport a restarted fire_server was, in
  // about one run in three, not heard by the agents for 30 s (stale SHM ports of the killed one).
  setenv("FIREFLEET_DDS_PROFILE",
         (std::string(FIREFLEET_SOURCE_ROOT) + "/deploy/faultlab/firefleet_faults.xml").c_str(), 1);
  const core::EpisodeResult ref = Uninterrupted();
  ASSERT_GE(ref.t_final, 20) << "the episode is too short to kill the server in the middle";
  const std::string dir = testing::TestDir("server-restart");
  const std::string checkpoint = dir + "/world.ffwc";
  Process station(StationArgs(), dir + "/station.log");
  std::vector<std::unique_ptr<Process>> agents = StartAgents(dir);
  auto server = std::make_unique<Process>(ServerArgs(checkpoint, dir + "/first.json"),
                                          dir + "/first.log");
  // Kill between two model updates, a third of the way in.
  const int kill_t = ref.t_final / 3;
  ASSERT_GE(WaitForCheckpoint(checkpoint, kill_t, 60, *server), kill_t) << server->log();
  std::this_thread::sleep_for(std::chrono::milliseconds(15));  // a few steps past the update
  server->Kill();
  // The killed server's shared-memory ports stay behind; a new participant reusing them is not
  // heard (seen as "0/4 agents ready"), so clean them as an operator would.
  testing::CleanSharedMemory();
  const core::WorldCheckpoint at_kill = core::LoadCheckpointFile(checkpoint);
  ASSERT_LT(at_kill.t, ref.t_final) << "the episode ended before the kill";

  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the world is gone
  for (auto& a : agents) EXPECT_TRUE(a->running()) << a->log();
  Process second(ServerArgs(checkpoint, dir + "/second.json"), dir + "/second.log");
  ASSERT_TRUE(second.Wait(90000)) << "restarted fire_server did not finish\n" << second.log();
  ASSERT_TRUE(second.exited_ok()) << second.log();

  const nlohmann::json e =
      nlohmann::json::parse(testing::ReadFile(dir + "/second.json")).at("episodes").at(0);
  // Resumed exactly at the last completed model update: none lost.
  EXPECT_EQ(e.at("resumed_tau").get<long long>(), at_kill.tau);
  EXPECT_EQ(e.at("forest_digest").get<std::string>(), ref.forest_digest);
  EXPECT_EQ(e.at("t_final").get<int>(), ref.t_final);
  EXPECT_EQ(e.at("tau_final").get<long long>(), ref.tau_final);
  EXPECT_DOUBLE_EQ(e.at("f").get<double>(), ref.f);
  EXPECT_EQ(e.at("missed_commands").get<int>(), 0) << second.log();
  EXPECT_FALSE(std::filesystem::exists(checkpoint)) << "checkpoint left after the last episode";
  for (int k = 0; k < kAgents; ++k) {
    ASSERT_TRUE(agents[k]->Wait(15000)) << "agent " << k << " did not finish";
    EXPECT_TRUE(agents[k]->exited_ok()) << agents[k]->log();
  }
  station.Signal(SIGTERM);
  station.Wait(5000);
  testing::CleanSharedMemory();
}

// Paced (wall clock): the restarted server keeps the pace from the step it resumes at; it does
// not first wait out the steps the killed server already played.
TEST(ServerRestart, PacedServerResumesAtItsPace) {
  setenv("FIREFLEET_DDS_PROFILE",
         (std::string(FIREFLEET_SOURCE_ROOT) + "/deploy/faultlab/firefleet_faults.xml").c_str(), 1);
  constexpr int kPeriodMs = 50;
  const core::EpisodeResult ref = Uninterrupted();
  const std::string dir = testing::TestDir("server-restart-paced");
  const std::string checkpoint = dir + "/world.ffwc";
  Process station(StationArgs(), dir + "/station.log");
  std::vector<std::unique_ptr<Process>> agents = StartAgents(dir, kPeriodMs);
  auto server = std::make_unique<Process>(ServerArgs(checkpoint, dir + "/first.json", kPeriodMs),
                                          dir + "/first.log");
  const int kill_t = ref.t_final / 2;
  ASSERT_GE(WaitForCheckpoint(checkpoint, kill_t, 90, *server), kill_t) << server->log();
  server->Kill();
  testing::CleanSharedMemory();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const auto restart = Clock::now();
  Process second(ServerArgs(checkpoint, dir + "/second.json", kPeriodMs), dir + "/second.log");
  ASSERT_TRUE(second.Wait(120000)) << "restarted fire_server did not finish\n" << second.log();
  const double wall = std::chrono::duration<double>(Clock::now() - restart).count();
  ASSERT_TRUE(second.exited_ok()) << second.log();
  const nlohmann::json e =
      nlohmann::json::parse(testing::ReadFile(dir + "/second.json")).at("episodes").at(0);
  const long long resumed = e.at("resumed_tau").get<long long>();
  const long long played = e.at("tau_final").get<long long>() - resumed;
  ASSERT_GT(resumed, 0);
  ASSERT_GT(played, 20);
  // The steps it played at 50 ms each, plus discovery, the first (lock-step) step and exit:
  // 3.07 s in one CI run. Waiting out the first server's `resumed` steps again added resumed x
  // 50 ms on top (8.1 s over the played steps in the run that found it).
  EXPECT_LT(wall, played * kPeriodMs / 1000.0 + 5.0) << "resumed at tau " << resumed;
  EXPECT_GT(wall, played * kPeriodMs / 1000.0 - 1.0) << "not paced";
  EXPECT_GT(e.at("f").get<double>(), 0.0);
  for (auto& a : agents) a->Wait(15000);
  station.Signal(SIGTERM);
  station.Wait(5000);
  testing::CleanSharedMemory();
}

}  // namespace
}  // namespace firefleet
