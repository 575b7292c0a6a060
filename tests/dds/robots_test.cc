// Robots over DDS (issue 11, docs/robots.md): simulated unicycles in uav_agent publish their poses,
// fire_server --poses tracked takes each agent's cell from them. Real binaries on a private DDS
// domain per test (217..220), inside a private network namespace where allowed (in_netns.sh).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/cli/fleet_plan.h"
#include "runtime/core/robots/arena.h"
#include "runtime/dds/convert.h"
#include "runtime/dds/topics.h"
#include "tests/dds/process_test_util.h"

namespace firefleet {
namespace {

using testing::BinDir;
using testing::Process;
using Clock = std::chrono::steady_clock;

const std::string kArena = std::string(FIREFLEET_SOURCE_ROOT) + "/deploy/arenas/robotarium.ini";

// The paper's hardware configuration (4 robots, 10 x 10, u_limit 2) with starts on the forest.
cli::CommonOptions HardwareWorldOptions(const std::string& policy, int seed) {
  cli::CommonOptions o;
  o.world.agents = 4;
  o.world.forest.height = 10;
  o.world.fires = 2;
  o.world.u_limit = 2;
  o.policy = policy;
  o.starts = "uniform";
  o.bounds = "rim";  // the hardware commands keep every robot on the floor's frame
  o.seed = seed;
  return o;
}

std::vector<std::string> HardwareWorld(const std::string& policy, int seed) {
  return cli::ToArgs(HardwareWorldOptions(policy, seed));
}

nlohmann::json RunJson(std::vector<std::string> argv, const std::vector<std::string>& world,
                       const std::string& dir, const std::string& name, int timeout_ms) {
  argv.insert(argv.end(), world.begin(), world.end());
  argv.push_back("--json");
  argv.push_back(dir + "/" + name + ".json");
  Process p(argv, dir + "/" + name + ".log");
  EXPECT_TRUE(p.Wait(timeout_ms)) << name << " did not finish";
  EXPECT_TRUE(p.exited_ok()) << p.log();
  return nlohmann::json::parse(testing::ReadFile(dir + "/" + name + ".json"));
}

void ExpectNoViolations(const nlohmann::json& j) {
  EXPECT_EQ(j.at("collisions").get<long long>(), 0);
  EXPECT_EQ(j.at("boundary_violations").get<long long>(), 0);
  EXPECT_EQ(j.at("actuator_violations").get<long long>(), 0);
  // The counters saw the robots: most control steps had every robot's pose.
  EXPECT_GT(j.at("checked_control_steps").get<long long>(), 100);
  EXPECT_GE(j.at("min_separation_m").get<double>(), 0.135);
}

// A tracked launch of noise-free robots ends with the digest of `firefleet sim`: they only take
// time. And the robots drove: simulated time, distance per agent, no violation.
TEST(DdsRobots, TrackedLaunchMatchesSimDigest) {
  const std::string dir = testing::TestDir("robots-tracked");
  for (const char* policy : {"heuristic", "madqn"}) {
    const std::vector<std::string> world = HardwareWorld(policy, 1);
    const nlohmann::json sim =
        RunJson({BinDir() + "/firefleet", "sim"}, world, dir, std::string("sim-") + policy, 60000);
    auto run = [&](const std::string& name) {
      return RunJson({BinDir() + "/firefleet", "launch", "--arena", kArena, "--vehicle", "unicycle",
                      "--time-scale", "0", "--domain", "217", "--quiet", "--logs", dir + "/" + name},
                     world, dir, name, 200000);
    };
    nlohmann::json launch = run(std::string("launch-") + policy);
    // The processes' scheduling can, rarely (2 of 58 madqn launches measured, docs/robots.md),
    // jam a step that the in-process run does not; such a run shows the timeout. It is run once
    // more; a digest that differs without a timeout fails at once.
    if (launch.at("arrival_timeouts").get<long long>() > 0) {
      std::fprintf(stderr, "%s: a step timed out; running the launch once more\n", policy);
      testing::CleanSharedMemory();
      launch = run(std::string("launch-again-") + policy);
    }
    testing::CleanSharedMemory();
    EXPECT_EQ(launch.at("forest_digest"), sim.at("forest_digest")) << policy;
    EXPECT_EQ(launch.at("tau_final"), sim.at("tau_final")) << policy;
    EXPECT_EQ(launch.at("arrival_timeouts").get<long long>(), 0) << policy;
    ExpectNoViolations(launch);
    ASSERT_EQ(launch.at("distance_m").size(), 4u);
    double driven = 0.0;
    for (const auto& d : launch.at("distance_m")) driven += d.get<double>();
    EXPECT_GT(driven, 0.1 * launch.at("tau_final").get<double>() / 4) << "robots barely moved";
    EXPECT_GT(launch.at("sim_time_s").get<double>(), 0.3 * launch.at("tau_final").get<double>());
  }
}

// Tracker noise (1 mm, 0.005 rad) and actuation noise (5 mm/s): the run still completes with no
// violation. The 0.14 m barrier leaves 5 mm over the 0.135 m collision check, which 1-2 mm of
// pose noise already uses up in places (docs/robots.md: more noise needs larger cells).
TEST(DdsRobots, NoisyTrackedLaunchCompletesWithoutViolations) {
  const std::string dir = testing::TestDir("robots-noisy");
  const nlohmann::json launch = RunJson(
      {BinDir() + "/firefleet", "launch", "--arena", kArena, "--time-scale", "0", "--pose-noise",
       "0.001", "--heading-noise", "0.005", "--actuation-noise", "0.005", "--domain", "218",
       "--quiet", "--logs", dir},
      HardwareWorld("heuristic", 2), dir, "launch", 200000);
  testing::CleanSharedMemory();
  EXPECT_GT(launch.at("tau_final").get<long long>(), 0);
  ExpectNoViolations(launch);
}

// Processes started by hand: fire_server tracked, 4 robots, a station (one fleet plan,
// runtime/cli/fleet_plan.h).
struct TrackedFleet {
  TrackedFleet(const std::string& dir, int domain, int seed) {
    cli::CommonOptions world = HardwareWorldOptions("heuristic", seed);
    cli::FinishWorldOptions(world);
    cli::FleetTimings t;
    t.beacon_wait_ms = 300;
    t.peer_timeout_ms = 1000;
    t.command_timeout_ms = 1000;
    t.agent_timeout_ms = 1500;
    t.radio_wait_ms = 150;
    cli::FleetSettings s;
    s.dds.domain_id = domain;
    s.result_json = dir + "/server.json";
    s.verbose_agents = true;
    s.robots = {.vehicle = "unicycle", .arena = kArena, .time_scale = 0.0};
    const cli::FleetPlan plan = cli::PlanFleet(world, t, s);
    station = std::make_unique<Process>(cli::Argv(BinDir() + "/base_station", plan.station),
                                        dir + "/station.log");
    for (const cli::UavAgentCommandLine& a : plan.agents) {
      agents.push_back(std::make_unique<Process>(cli::Argv(BinDir() + "/uav_agent", a),
                                                 dir + "/agent" + std::to_string(a.id) + ".log"));
    }
    server = std::make_unique<Process>(cli::Argv(BinDir() + "/fire_server", plan.server),
                                       dir + "/server.log");
  }
  std::unique_ptr<Process> station;
  std::vector<std::unique_ptr<Process>> agents;
  std::unique_ptr<Process> server;
};

// A participant that is not agent K's sends poses for K, poses off the floor and NaN poses: all
// rejected and counted by fire_server, and the episode is the one of `sim`.
TEST(DdsRobots, ForgedOutsideAndNanPosesAreRejectedAndCounted) {
  const std::string dir = testing::TestDir("robots-forged");
  const int domain = 219;
  dds::ParticipantOptions po;
  po.domain_id = domain;
  po.name = "test_rogue";
  dds::Participant rogue(po);
  dds::Writer<msg::RobotPose> writer(rogue, dds::kPoseTopic, dds::kPoseQos);
  dds::Reader<msg::WorldTick> ticks(rogue, dds::kTickTopic, dds::kTickQos);
  TrackedFleet fleet(dir, domain, 3);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  int sent = 0;
  std::int64_t step = 1000000;  // far ahead of the real robots' clocks
  while (fleet.server->running()) {
    msg::WorldTick t;
    std::uint32_t episode = 0;
    while (ticks.Take(t)) episode = t.episode();
    for (std::uint32_t k = 0; k < 4; ++k) {
      msg::RobotPose m;
      m.agent_id(k);
      m.episode(episode);
      m.step(step);
      m.stamp_s(0.033 * static_cast<double>(step));
      m.x(-1.5 + 0.1 * k);  // plausible, in the arena: would move agent k's cell if believed
      m.y(0.9);
      writer.Write(m);   // not the owner
      m.x(5.0);
      writer.Write(m);   // off the floor
      m.x(nan);
      writer.Write(m);   // not a number
      sent += 3;
    }
    ++step;
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
  }
  ASSERT_TRUE(fleet.server->exited_ok()) << fleet.server->log();
  testing::CleanSharedMemory();
  ASSERT_GT(sent, 100);
  const nlohmann::json j = nlohmann::json::parse(testing::ReadFile(dir + "/server.json"));
  const std::string rejects = j.at("rejects").get<std::string>();
  for (const char* reason : {"not_owner", "outside_arena", "bad_value"}) {
    EXPECT_NE(rejects.find(reason), std::string::npos) << reason << " not in " << rejects;
  }
  // The episode is the in-process one.
  const nlohmann::json sim = RunJson({BinDir() + "/firefleet", "sim"},
                                     HardwareWorld("heuristic", 3), dir, "sim", 60000);
  const nlohmann::json& e = j.at("episodes").at(0);
  EXPECT_EQ(e.at("forest_digest"), sim.at("forest_digest"));
  EXPECT_EQ(e.at("collisions").get<long long>(), 0);
}

// One robot's process is killed mid-episode: fire_server stops waiting for it, the others drive
// on (they stop waiting for its poses) and the episode completes.
TEST(DdsRobots, KilledRobotLeavesTheOthersToFinish) {
  const std::string dir = testing::TestDir("robots-kill");
  const int domain = 220;
  dds::ParticipantOptions po;
  po.domain_id = domain;
  po.name = "test_observer";
  dds::Participant observer(po);
  dds::Reader<msg::WorldTick> ticks(observer, dds::kTickTopic, dds::kTickQos);
  TrackedFleet fleet(dir, domain, 5);
  std::int64_t tau = -1;
  const auto deadline = Clock::now() + std::chrono::seconds(60);
  while (tau < 6 && Clock::now() < deadline) {
    msg::WorldTick t;
    while (ticks.Take(t)) tau = std::max<std::int64_t>(tau, t.tau());
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_GE(tau, 6) << fleet.server->log();
  fleet.agents[1]->Kill();
  ASSERT_TRUE(fleet.server->Wait(150000)) << "fire_server did not finish";
  ASSERT_TRUE(fleet.server->exited_ok()) << fleet.server->log();
  testing::CleanSharedMemory();
  const nlohmann::json e =
      nlohmann::json::parse(testing::ReadFile(dir + "/server.json")).at("episodes").at(0);
  EXPECT_GT(e.at("tau_final").get<long long>(), 6);
  EXPECT_NE(fleet.server->log().find("agent 1 silent"), std::string::npos) << fleet.server->log();
  for (int k : {0, 2, 3}) {
    ASSERT_TRUE(fleet.agents[k]->Wait(10000)) << "agent " << k << " did not finish";
    EXPECT_TRUE(fleet.agents[k]->exited_ok()) << fleet.agents[k]->log();
  }
}

}  // namespace
}  // namespace firefleet
