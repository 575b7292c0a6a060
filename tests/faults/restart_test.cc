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
#include "runtime/events/event_log.h"
#include "tests/dds/process_test_util.h"

namespace firefleet {
namespace {

using testing::BinDir;
using testing::Process;
using Clock = std::chrono::steady_clock;

constexpr int kAgents = 4;
constexpr int kSeed = 1;
constexpr int kDomain = 221;

core::WorldConfig WorldConfig() {
  core::WorldConfig c;
  c.forest.height = c.forest.width = 20;
  c.fires = 2;
  c.agents = kAgents;
  return c;
}

core::EpisodeResult Uninterrupted(std::uint64_t seed = kSeed) {
  core::HeuristicPolicy policy;
  return core::RunEpisode(WorldConfig(), seed, &policy);
}

// The fleet (runtime/cli/fleet_plan.h) that writes `checkpoint` and its result to `json`.
// `tau_period_ms` > 0: paced, with short beacon waits (agents 40 ms, relay 30 ms).
// `events_dir`: where the nodes write their events ("" = none).
cli::FleetPlan Plan(const std::string& checkpoint = "", const std::string& json = "",
                    int tau_period_ms = 0, const std::string& events_dir = "",
                    std::uint64_t seed = kSeed) {
  cli::CommonOptions world;
  world.world.forest.height = 20;
  world.world.fires = 2;
  world.world.agents = kAgents;
  world.seed = static_cast<long long>(seed);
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
  s.events_dir = events_dir;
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

// The checkpoint fire_server writes after model update `t` of the uninterrupted episode `seed`
// (taken in-process).
core::WorldCheckpoint CheckpointAtUpdate(std::uint64_t seed, int t) {
  core::HeuristicPolicy policy;
  core::Simulation sim(WorldConfig(), seed);
  core::MoveChooser chooser;
  std::vector<core::Move> moves;
  while (!sim.Done() && sim.world().t() < t) {
    chooser.Choose(sim.Sense(policy.needs_interval_memory()), policy, moves);
    sim.Act(moves);
  }
  return core::CaptureCheckpoint(sim.world(), 0, seed);
}

// A fire_server resuming mid-episode with agents that have no state of the episode -- each
// killed with it and respawned, as `firefleet launch` does, so the new server binds it as a new
// agent and no given-up predecessor is left to count. They act with a fresh memory, not the one
// the episode gave them, and the run may leave `sim`; each says so (`state_lost`), so the run
// is not reported exact. (LaunchSurvivesRandomKillsAndReportsThem, when the kills of two agents
// and fire_server landed in the same step, reported `exact: true` with another digest: seed 12,
// resumed at update 55 (tau 330), the digest of this test.)
TEST(ServerRestart, FreshAgentsInAResumedEpisodeCountTheirLostState) {
  setenv("FIREFLEET_DDS_PROFILE",
         (std::string(FIREFLEET_SOURCE_ROOT) + "/deploy/faultlab/firefleet_faults.xml").c_str(), 1);
  constexpr std::uint64_t kLaunchSeed = 12;
  const core::EpisodeResult ref = Uninterrupted(kLaunchSeed);
  const std::string dir = testing::TestDir("server-restart-fresh-agents");
  const std::string checkpoint = dir + "/world.ffwc";
  const core::WorldCheckpoint at = CheckpointAtUpdate(kLaunchSeed, 55);
  ASSERT_EQ(at.tau, 330);
  core::SaveCheckpointFile(checkpoint, at);
  const cli::FleetPlan plan = Plan(checkpoint, dir + "/server.json", 0, dir, kLaunchSeed);
  Process station(cli::Argv(BinDir() + "/base_station", plan.station), dir + "/station.log");
  std::vector<std::unique_ptr<Process>> agents;
  for (const cli::UavAgentCommandLine& a : plan.agents) {
    agents.push_back(std::make_unique<Process>(cli::Argv(BinDir() + "/uav_agent", a),
                                               dir + "/agent" + std::to_string(a.id) + ".log"));
  }
  Process server(cli::Argv(BinDir() + "/fire_server", plan.server), dir + "/server.log");
  ASSERT_TRUE(server.Wait(90000)) << "fire_server did not finish\n" << server.log();
  ASSERT_TRUE(server.exited_ok()) << server.log();
  for (auto& a : agents) ASSERT_TRUE(a->Wait(15000)) << a->log();
  station.Signal(SIGTERM);
  station.Wait(5000);
  testing::CleanSharedMemory();

  const nlohmann::json e =
      nlohmann::json::parse(testing::ReadFile(dir + "/server.json")).at("episodes").at(0);
  EXPECT_EQ(e.at("resumed_tau").get<long long>(), at.tau);
  const std::vector<nlohmann::json> events = events::ReadEventsInDir(dir);
  for (int k = 0; k < kAgents; ++k) {
    int lost = 0;
    for (const nlohmann::json& ev : events) {
      if (ev.value("event", "") == "deviation" && ev.value("kind", "") == events::kStateLost &&
          ev.value("agent", -1) == k) {
        ++lost;
        EXPECT_EQ(ev.value("tau", -1LL), at.tau);
      }
    }
    EXPECT_EQ(lost, 1) << "agent " << k << " joined at tau " << at.tau << " without its state";
  }
  // What the count stands for: this world with fresh agents from the checkpoint on is not sim's.
  EXPECT_NE(e.at("forest_digest").get<std::string>(), ref.forest_digest);
}

}  // namespace
}  // namespace firefleet
