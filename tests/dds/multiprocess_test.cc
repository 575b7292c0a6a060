// Multi-process tests: the real fire_server, uav_agent and base_station binaries (and
// `firefleet launch`) on a private DDS domain per test, inside a private network namespace
// when the machine allows it (see in_netns.sh). They assert on what the processes publish and
// report, against the in-process reference core::RunEpisode. Domains 201..210 (tests/viz uses
// 100..199); in_netns.sh also gives each test a private /dev/shm where it can.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <regex>
#include <sstream>
#include <algorithm>
#include <signal.h>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/events/event_log.h"
#include "runtime/cli/fleet_plan.h"
#include "runtime/core/policy.h"
#include "runtime/core/simulator.h"
#include "runtime/dds/convert.h"
#include "runtime/dds/topics.h"
#include "tests/dds/process_test_util.h"

namespace firefleet {
namespace {

using testing::BinDir;
using testing::Process;
using Clock = std::chrono::steady_clock;

// The small world every test runs: 20 x 20 forest, 2 x 2 fire, 4 agents.
struct World {
  int agents = 4;
  int capacity = 0;
  long long seed = 1;
  std::string bounds = "none";  // --bounds
};

core::EpisodeResult InProcess(const World& w) {
  core::WorldConfig c;
  c.forest.height = c.forest.width = 20;
  c.fires = 2;
  c.agents = w.agents;
  c.capacity = w.capacity;
  c.bounds = core::ParseBounds(w.bounds);
  core::HeuristicPolicy policy;
  return core::RunEpisode(c, static_cast<std::uint64_t>(w.seed), &policy);
}

// Timeouts of one deployment (ms), and its radio.
struct Timeouts {
  std::string radio = "fused";  // the nodes' default
  int beacon_wait = 1000;
  int peer_timeout = 3000;
  int refill_wait = 1000;
  int command_timeout = 4000;
  int agent_timeout = 5000;
  int join_timeout = 30000;
};

// The world options of `w`, finished as fire_server finishes them.
cli::CommonOptions WorldOptions(const World& w) {
  cli::CommonOptions o;
  o.world.forest.height = 20;
  o.world.fires = 2;
  o.world.agents = w.agents;
  o.world.capacity = w.capacity;
  o.bounds = w.bounds;
  o.seed = w.seed;
  cli::FinishWorldOptions(o);
  return o;
}

// The deployment of `w` on `domain` (runtime/cli/fleet_plan.h). `json`: fire_server's result
// file; `events`: a directory for each node's <node>.events.jsonl ("" = none).
cli::FleetPlan Plan(const World& w, int domain, const Timeouts& t, const std::string& json = "",
                    const std::string& events = "") {
  cli::FleetTimings timings;
  timings.beacon_wait_ms = t.beacon_wait;
  // The relay waits for late beacons almost as long as the agents do (as launch sets it).
  timings.radio_wait_ms = t.beacon_wait - 150;
  timings.peer_timeout_ms = t.peer_timeout;
  timings.refill_wait_ms = t.refill_wait;
  timings.command_timeout_ms = t.command_timeout;
  timings.agent_timeout_ms = t.agent_timeout;
  timings.join_timeout_ms = t.join_timeout;
  cli::FleetSettings s;
  s.radio = t.radio;
  s.dds.domain_id = domain;
  s.result_json = json;
  s.events_dir = events;
  s.verbose_agents = true;
  return cli::PlanFleet(WorldOptions(w), timings, s);
}

std::vector<std::string> ServerArgs(const World& w, int domain, const Timeouts& t,
                                    const std::string& json, const std::string& events = "") {
  return cli::Argv(BinDir() + "/fire_server", Plan(w, domain, t, json, events).server);
}

std::vector<std::string> AgentArgs(const World& w, int id, int domain, const Timeouts& t,
                                   const std::string& events = "") {
  return cli::Argv(BinDir() + "/uav_agent", Plan(w, domain, t, "", events).agents.at(id));
}

std::vector<std::string> StationArgs(const World& w, int domain, const std::string& events = "") {
  return cli::Argv(BinDir() + "/base_station", Plan(w, domain, Timeouts{}, "", events).station);
}

nlohmann::json ReadJson(const std::string& path) {
  return nlohmann::json::parse(testing::ReadFile(path));
}

// A DDS participant of the test itself, reading the clock and the agents' status.
class Observer {
 public:
  explicit Observer(int domain)
      : participant_([&] {
          dds::ParticipantOptions o;
          o.domain_id = domain;
          o.name = "test_observer";
          return o;
        }()),
        ticks_(participant_, dds::kTickTopic, dds::kTickQos),
        status_(participant_, dds::kStatusTopic, dds::kStatusQos) {}

  dds::Participant& participant() { return participant_; }

  // Drains the readers; returns the latest tick's tau (-1 before the first tick).
  std::int64_t Poll() {
    msg::WorldTick t;
    while (ticks_.Take(t)) tau_ = std::max<std::int64_t>(tau_, t.tau());
    msg::AgentStatus s;
    while (status_.Take(s)) statuses_.push_back(s);
    return tau_;
  }
  // Polls until the clock reaches `tau` or `ms` pass. Returns the tau reached.
  std::int64_t WaitForTau(std::int64_t tau, int ms) {
    const auto deadline = Clock::now() + std::chrono::milliseconds(ms);
    while (Poll() < tau && Clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return tau_;
  }
  const std::vector<msg::AgentStatus>& statuses() const { return statuses_; }

 private:
  dds::Participant participant_;
  dds::Reader<msg::WorldTick> ticks_;
  dds::Reader<msg::AgentStatus> status_;
  std::int64_t tau_ = -1;
  std::vector<msg::AgentStatus> statuses_;
};

void ExpectSameEpisode(const nlohmann::json& e, const core::EpisodeResult& ref) {
  EXPECT_EQ(e.at("forest_digest").get<std::string>(), ref.forest_digest);
  EXPECT_EQ(e.at("t_final").get<int>(), ref.t_final);
  EXPECT_EQ(e.at("tau_final").get<long long>(), ref.tau_final);
  EXPECT_DOUBLE_EQ(e.at("f").get<double>(), ref.f);
}

// Issue 21's promise: a run is exact (no deviation in any node's events) and equals `sim`, or
// it is inexact and its deviations are counted. So a digest that differs must come with
// deviations. `e`: the episode's result (server or launch JSON).
void ExpectExactOrCounted(const std::string& dir, const nlohmann::json& e,
                          const core::EpisodeResult& ref) {
  const auto deviations = events::DeviationsByEpisode(events::ReadEventsInDir(dir));
  if (deviations.empty()) {
    EXPECT_EQ(e.at("forest_digest").get<std::string>(), ref.forest_digest)
        << "an exact run (no deviation) must equal sim";
  }
  if (e.contains("exact")) EXPECT_EQ(e.at("exact").get<bool>(), deviations.empty()) << e.dump();
}

void RunLaunchAndCompare(const World& w, int domain, const std::string& name,
                         const std::string& radio = "relay") {
  const std::string dir = testing::TestDir(name);
  const std::string json = dir + "/launch.json";
  Process launch({BinDir() + "/firefleet", "launch", "--forest", "20", "--fires", "2", "--agents",
                  std::to_string(w.agents), "--capacity", std::to_string(w.capacity), "--seed",
                  std::to_string(w.seed), "--domain", std::to_string(domain), "--radio", radio,
                  "--quiet", "--logs", dir, "--json", json},
                 dir + "/launch.log");
  ASSERT_TRUE(launch.Wait(120000)) << "launch did not finish";
  ASSERT_TRUE(launch.exited_ok()) << launch.log();
  const nlohmann::json j = ReadJson(json);
  ExpectSameEpisode(j, InProcess(w));
  EXPECT_TRUE(j.at("exact").get<bool>()) << j.at("deviations").dump();
  EXPECT_EQ(j.at("processes").get<int>(), w.agents + 2);
  EXPECT_GT(j.at("tau_per_s").get<double>(), 0.0);
}

TEST(DdsRuntime, LaunchedEpisodeMatchesInProcessDigest) {
  RunLaunchAndCompare({4, 0, 1}, 201, "launch-unlimited");
}

// Beacons straight from agent to agent (C x C deliveries) instead of fire_server's radio frame:
// the same episode.
TEST(DdsRuntime, DirectRadioEpisodeMatchesInProcessDigest) {
  RunLaunchAndCompare({4, 0, 2}, 207, "launch-direct", "direct");
}

// fire_server simulating the radio from the positions it knows and sending each agent its image
// and the step's frame in one sample (the agents send no beacon): the same episode, with
// unlimited and with limited tanks.
TEST(DdsRuntime, FusedRadioEpisodeMatchesInProcessDigest) {
  RunLaunchAndCompare({4, 0, 2}, 46, "launch-fused", "fused");
}

TEST(DdsRuntime, FusedRadioLimitedCapacityEpisodeMatchesInProcessDigest) {
  RunLaunchAndCompare({4, 1, 3}, 47, "launch-fused-limited", "fused");
}

// Discovery through a Discovery Server that launch starts (the default from 30 agents on, here
// asked for with 4): the same episode, and a tool told the server's address sees the fleet.
TEST(DdsRuntime, LaunchThroughADiscoveryServerMatchesSimAndToolsJoinIt) {
  const World w{4, 0, 5};
  const int domain = 45;
  const std::string dir = testing::TestDir("launch-discovery-server");
  const std::string server = "127.0.0.1:" + std::to_string(11811 + domain);  // launch's default
  // Started first: a client waits for its server, then discovers the fleet through it.
  Process echo({BinDir() + "/firefleet", "topic", "echo", dds::kResultTopic, "--count", "1",
                "--domain", std::to_string(domain), "--discovery-server", server},
               dir + "/echo.log");
  Process launch({BinDir() + "/firefleet", "launch", "--forest", "20", "--fires", "2", "--agents",
                  std::to_string(w.agents), "--seed", std::to_string(w.seed), "--discovery",
                  "server", "--domain", std::to_string(domain), "--quiet", "--logs", dir,
                  "--json", dir + "/launch.json"},
                 dir + "/launch.log");
  ASSERT_TRUE(launch.Wait(120000)) << "launch did not finish";
  ASSERT_TRUE(launch.exited_ok()) << launch.log();
  const nlohmann::json j = ReadJson(dir + "/launch.json");
  ExpectSameEpisode(j, InProcess(w));
  EXPECT_EQ(j.at("discovery"), "server");
  EXPECT_EQ(j.at("processes").get<int>(), w.agents + 3);
  ASSERT_TRUE(echo.Wait(15000)) << echo.log();
  EXPECT_NE(echo.log().find(j.at("forest_digest").get<std::string>()), std::string::npos)
      << echo.log();
  // launch stopped the Discovery Server it started: no fast-discovery-server on its port is
  // left running (the `fastdds discovery` wrapper, stopped by its pid, used to leave one).
  const std::string port = std::to_string(11811 + domain);
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    std::string cmdline = testing::ReadFile((entry.path() / "cmdline").string());
    std::replace(cmdline.begin(), cmdline.end(), '\0', ' ');
    if (cmdline.find("fast-discovery-server") == std::string::npos) continue;
    EXPECT_EQ(cmdline.find("-p " + port + " "), std::string::npos)
        << "left running: pid " << entry.path().filename() << ": " << cmdline;
  }
}

// `firefleet sim` and `firefleet launch` (on `domain`) of the same world options; returns both
// JSON results after checking that they played the same episode.
std::pair<nlohmann::json, nlohmann::json> ExpectLaunchEqualsSim(
    const std::string& name, int domain, const std::vector<std::string>& world) {
  const std::string dir = testing::TestDir(name);
  std::vector<std::string> sim = {BinDir() + "/firefleet", "sim", "--json", dir + "/sim.json"};
  std::vector<std::string> launch = {BinDir() + "/firefleet", "launch", "--domain",
                                     std::to_string(domain), "--quiet", "--logs", dir, "--json",
                                     dir + "/launch.json"};
  sim.insert(sim.end(), world.begin(), world.end());
  launch.insert(launch.end(), world.begin(), world.end());
  Process in_process(sim, dir + "/sim.log");
  EXPECT_TRUE(in_process.Wait(60000) && in_process.exited_ok()) << in_process.log();
  Process launched(launch, dir + "/launch.log");
  EXPECT_TRUE(launched.Wait(120000)) << "launch did not finish";
  EXPECT_TRUE(launched.exited_ok()) << launched.log();
  const nlohmann::json a = ReadJson(dir + "/sim.json");
  const nlohmann::json b = ReadJson(dir + "/launch.json");
  EXPECT_EQ(b.at("forest_digest").get<std::string>(), a.at("forest_digest").get<std::string>());
  EXPECT_EQ(b.at("tau_final").get<long long>(), a.at("tau_final").get<long long>());
  return {a, b};
}

// MADQN onboard with a model update every 3 steps instead of 6: the agents' memory of treated
// trees starts over with the world's model updates (uav_agent --u-limit, passed by launch), so
// the launched fleet plays exactly `firefleet sim`.
TEST(DdsRuntime, MadqnLaunchWithAnotherULimitMatchesSim) {
  ExpectLaunchEqualsSim("launch-madqn-ulimit", 208,
                        {"--forest", "20", "--fires", "2", "--agents", "4", "--policy", "madqn",
                         "--u-limit", "3", "--seed", "4"});
}

// --bounds rim in the hardware configuration with the robotarium model: every uav_agent keeps
// its moves in the frame (uav_agent --bounds and --forest, passed by launch), as `sim` does. The
// seed is one whose unbounded episode leaves the frame, so the bounds change the episode.
TEST(DdsRuntime, BoundedLaunchMatchesSim) {
  const std::string model = std::string(FIREFLEET_SOURCE_ROOT) + "/models/madqn_robotarium.ffm";
  std::vector<std::string> world = {"--agents",  "4",  "--forest", "10",      "--fires",  "2",
                                    "--u-limit", "2",  "--starts", "uniform", "--policy", "madqn",
                                    "--model",   model, "--seed",  "11"};
  const nlohmann::json unbounded = ExpectLaunchEqualsSim("launch-unbounded", 210, world).first;
  world.insert(world.end(), {"--bounds", "rim"});
  const auto [sim, launch] = ExpectLaunchEqualsSim("launch-bounds-rim", 210, world);
  EXPECT_EQ(launch.at("config").at("bounds"), "rim");
  EXPECT_NE(sim.at("forest_digest"), unbounded.at("forest_digest"));
}

// Issue 25's world options through the processes: wind (which the agents also get and check),
// a terrain file and three ignitions reach fire_server from launch, and the fleet plays exactly
// `firefleet sim`'s episode, which they change.
TEST(DdsRuntime, WindTerrainAndIgnitionsLaunchMatchesSim) {
  const std::string terrain = std::string(FIREFLEET_SOURCE_ROOT) + "/deploy/terrains/ridge.pgm";
  std::vector<std::string> world = {"--agents", "6", "--fires", "2", "--ignitions", "3",
                                    "--capacity", "10", "--seed", "5"};
  const nlohmann::json calm = ExpectLaunchEqualsSim("launch-calm", 196, world).first;
  world.insert(world.end(), {"--wind-speed", "8", "--wind-direction", "45", "--terrain", terrain});
  const auto [sim, launch] = ExpectLaunchEqualsSim("launch-wind-terrain", 196, world);
  EXPECT_EQ(launch.at("config").at("wind_speed"), 8.0);
  EXPECT_EQ(launch.at("config").at("terrain"), terrain);
  EXPECT_NE(sim.at("forest_digest"), calm.at("forest_digest"));
}

// The wind-aware model onboard: every uav_agent fills its observations' wind from its own
// --wind-speed / --wind-direction (what the extended-wind features read), so the launched fleet
// plays `firefleet sim`'s episode; calm, the same model plays another one.
TEST(DdsRuntime, WindModelLaunchMatchesSim) {
  const std::string model = std::string(FIREFLEET_SOURCE_ROOT) + "/models/madqn_wind.ffm";
  std::vector<std::string> world = {"--agents", "6", "--policy", "madqn", "--model", model,
                                    "--seed", "5"};
  const nlohmann::json calm = ExpectLaunchEqualsSim("launch-wind-model-calm", 197, world).first;
  world.insert(world.end(), {"--wind-speed", "8", "--wind-direction", "45"});
  const nlohmann::json sim = ExpectLaunchEqualsSim("launch-wind-model", 197, world).first;
  EXPECT_NE(sim.at("forest_digest"), calm.at("forest_digest"));
}

TEST(DdsRuntime, LaunchedLimitedCapacityEpisodeMatchesInProcessDigest) {
  // capacity 1: every drop empties the tank, so agents keep asking the station for refills.
  RunLaunchAndCompare({4, 1, 3}, 202, "launch-limited");
}

TEST(DdsRuntime, KilledAgentIsDroppedAndTheEpisodeStillCompletes) {
  const World w{4, 0, 4};
  const int domain = 203;
  Timeouts t;
  t.beacon_wait = 300;
  t.peer_timeout = 1000;
  t.command_timeout = 1000;
  t.agent_timeout = 1500;
  const std::string dir = testing::TestDir("kill-agent");
  Observer observer(domain);
  Process station(StationArgs(w, domain), dir + "/station.log");
  std::vector<std::unique_ptr<Process>> agents;
  for (int k = 0; k < w.agents; ++k) {
    agents.push_back(std::make_unique<Process>(AgentArgs(w, k, domain, t, dir),
                                               dir + "/agent" + std::to_string(k) + ".log"));
  }
  Process server(ServerArgs(w, domain, t, dir + "/server.json", dir), dir + "/server.log");
  const std::int64_t kill_tau = 40;
  ASSERT_GE(observer.WaitForTau(kill_tau, 60000), kill_tau) << server.log();
  agents[2]->Kill();
  ASSERT_TRUE(server.Wait(120000)) << "fire_server did not finish";
  observer.Poll();
  testing::CleanSharedMemory();
  ASSERT_TRUE(server.exited_ok()) << server.log();

  const nlohmann::json e = ReadJson(dir + "/server.json").at("episodes").at(0);
  EXPECT_GT(e.at("missed_commands").get<int>(), 0);
  EXPECT_GT(e.at("tau_final").get<long long>(), kill_tau);
  // Inexact, and it says so: the server gave agent 2 up and stepped without its commands.
  EXPECT_EQ(e.at("deviations").value("agent_given_up", 0), 1) << e.dump();
  EXPECT_GT(e.at("deviations").value("command_timeout", 0), 0) << e.dump();
  ExpectExactOrCounted(dir, e, InProcess(w));
  // The structured events: the server gave up on agent 2 (once), every survivor dropped it.
  const auto server_events = events::ReadEvents(dir + "/fire_server.events.jsonl");
  int given_up_2 = 0;
  for (const nlohmann::json& ev : server_events) {
    if (ev.at("event") == "given_up" && ev.at("agent") == 2) ++given_up_2;
  }
  EXPECT_EQ(given_up_2, 1) << server.log();
  for (int k : {0, 1, 3}) {
    ASSERT_TRUE(agents[k]->Wait(10000));
    int dropped_2 = 0;
    for (const nlohmann::json& ev :
         events::ReadEvents(dir + "/uav_agent_" + std::to_string(k) + ".events.jsonl")) {
      if (ev.at("event") == "peer_dropped" && ev.at("peer") == 2) ++dropped_2;
    }
    EXPECT_GE(dropped_2, 1) << agents[k]->log();
  }
  // What the survivors publish: well after the timeouts, nobody's nearest agent is agent 2.
  int late = 0;
  for (const msg::AgentStatus& s : observer.statuses()) {
    if (s.agent_id() == 2 || s.tau() < kill_tau + 30) continue;
    ++late;
    EXPECT_NE(s.nearest_id(), 2) << "agent " << s.agent_id() << " at tau " << s.tau();
  }
  EXPECT_GT(late, 0);
}

// The children of `parent` (a launch) and their command lines, from /proc.
std::vector<std::pair<pid_t, std::string>> ChildrenOf(pid_t parent) {
  std::vector<std::pair<pid_t, std::string>> out;
  std::istringstream in(testing::ReadFile("/proc/" + std::to_string(parent) + "/task/" +
                                          std::to_string(parent) + "/children"));
  pid_t pid = 0;
  while (in >> pid) {
    std::string cmd = testing::ReadFile("/proc/" + std::to_string(pid) + "/cmdline");
    std::replace(cmd.begin(), cmd.end(), '\0', ' ');
    out.emplace_back(pid, cmd);
  }
  return out;
}

// The child of `launch` whose command line contains `what` (-1 if none).
pid_t ChildWith(pid_t launch, const std::string& what) {
  for (const auto& [pid, cmd] : ChildrenOf(launch)) {
    if (cmd.find(what) != std::string::npos) return pid;
  }
  return -1;
}

// kill -9 of agents, the station and fire_server at moments drawn from a seeded generator:
// `firefleet launch` respawns them (fire_server resumes from its checkpoint), finishes the
// episode, writes its JSON and lists every exit and respawn.
TEST(DdsRuntime, LaunchSurvivesRandomKillsAndReportsThem) {
  for (const int run : {0, 1}) {
    const int domain = 209 + run;
    const std::string dir = testing::TestDir("launch-kills-" + std::to_string(run));
    Observer observer(domain);
    Process launch({BinDir() + "/firefleet", "launch", "--forest", "20", "--fires", "2",
                    "--agents", "4", "--seed", std::to_string(11 + run), "--domain",
                    std::to_string(domain), "--quiet", "--logs", dir, "--json",
                    dir + "/launch.json"},
                   dir + "/launch.log");
    std::mt19937 rng(static_cast<unsigned>(run));
    // Victims: two agents and the station; in the second run fire_server too.
    std::vector<std::string> victims = {"--id " + std::to_string(rng() % 4), "base_station",
                                        "--id " + std::to_string(rng() % 4)};
    if (run == 1) victims.push_back("bin/fire_server");
    // Each kill waits 5-14 steps past the step the test last saw, not past a fixed step: the
    // observer may discover the launch late, and fixed thresholds then all pass at once.
    std::int64_t tau = observer.WaitForTau(0, 90000);
    ASSERT_GE(tau, 0) << launch.log();
    int killed = 0;
    for (const std::string& victim : victims) {
      tau += 5 + static_cast<std::int64_t>(rng() % 10);
      const std::int64_t seen = observer.WaitForTau(tau, 90000);
      ASSERT_GE(seen, tau) << launch.log();
      tau = seen;
      const pid_t pid = ChildWith(launch.pid(), victim);
      ASSERT_GT(pid, 0) << "no child with " << victim;
      ASSERT_EQ(kill(pid, SIGKILL), 0);
      ++killed;
    }
    ASSERT_TRUE(launch.Wait(180000)) << "launch did not finish\n" << launch.log();
    testing::CleanSharedMemory();
    ASSERT_TRUE(launch.exited_ok()) << launch.log();
    const nlohmann::json j = ReadJson(dir + "/launch.json");
    EXPECT_TRUE(j.at("completed").get<bool>());
    EXPECT_GT(j.at("tau_final").get<long long>(), tau);
    ASSERT_EQ(static_cast<int>(j.at("exits").size()), killed) << j.at("exits").dump();
    for (const nlohmann::json& e : j.at("exits")) {
      EXPECT_EQ(e.at("signal").get<int>(), SIGKILL);
      EXPECT_EQ(e.at("action").get<std::string>(), "respawn");
      EXPECT_GT(e.at("wall_s").get<double>(), 0.0);
    }
    EXPECT_EQ(static_cast<int>(j.at("respawns").size()), killed);
    // Two kills can land in the same step, so the exits come in the order the launch reaped
    // them, not necessarily the order of the kills.
    int station_exits = 0;
    for (const nlohmann::json& e : j.at("exits")) {
      station_exits += e.at("role").get<std::string>() == "base_station" ? 1 : 0;
    }
    EXPECT_EQ(station_exits, 1) << j.at("exits").dump();
    ExpectExactOrCounted(dir, j, InProcess({4, 0, 11 + run}));
  }
}

// The non-empty lines of `text`.
std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty()) out.push_back(line);
  }
  return out;
}

// A launch whose model file is missing checks it before it spawns anything: within 5 s, a
// non-zero exit and sim's own error line, alone.
TEST(DdsRuntime, LaunchWithAMissingModelFailsAtOnceWithSimsLine) {
  const std::string dir = testing::TestDir("launch-bad-model");
  const std::vector<std::string> bad = {"--agents", "4", "--policy", "madqn", "--model",
                                        "/nonexistent.ffm"};
  std::vector<std::string> sim = {BinDir() + "/firefleet", "sim"};
  std::vector<std::string> launch = {BinDir() + "/firefleet", "launch", "--domain", "214",
                                     "--logs", dir};
  sim.insert(sim.end(), bad.begin(), bad.end());
  launch.insert(launch.end(), bad.begin(), bad.end());
  Process in_process(sim, dir + "/sim.log");
  ASSERT_TRUE(in_process.Wait(5000));
  const auto start = Clock::now();
  Process launched(launch, dir + "/launch.log");
  ASSERT_TRUE(launched.Wait(5000)) << "launch with a missing model still runs after 5 s";
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 5.0);
  EXPECT_FALSE(launched.exited_ok());
  const std::vector<std::string> lines = Lines(launched.log());
  ASSERT_EQ(lines.size(), 1u) << launched.log();
  const std::vector<std::string> sim_lines = Lines(in_process.log());
  ASSERT_EQ(sim_lines.size(), 1u) << in_process.log();
  // "firefleet launch: error: X" and "firefleet sim: error: X": the same X.
  const auto reason = [](const std::string& line) { return line.substr(line.find(": error:")); };
  EXPECT_EQ(reason(lines[0]), reason(sim_lines[0]));
  EXPECT_NE(lines[0].find("/nonexistent.ffm"), std::string::npos) << lines[0];
  // Nothing was started: no child log.
  EXPECT_FALSE(std::filesystem::exists(dir + "/uav_agent_0.log"));
}

// Every agent fails at start (an agent binary that only prints an error): the launch ends
// within seconds, its error line quotes the first agent's error and names the log folder.
TEST(DdsRuntime, LaunchWhoseAgentsAllFailAtStartEndsQuotingTheFirstError) {
  const std::string dir = testing::TestDir("launch-agents-fail");
  const std::string bin = dir + "/bin";
  std::filesystem::create_directories(bin);
  for (const char* node : {"fire_server", "base_station"}) {
    std::filesystem::create_symlink(BinDir() + "/" + node, bin + "/" + node);
  }
  {
    std::ofstream agent(bin + "/uav_agent");
    agent << "#!/bin/sh\necho 'uav_agent: error: this agent cannot start' >&2\nexit 1\n";
  }
  std::filesystem::permissions(bin + "/uav_agent", std::filesystem::perms::owner_all);
  const auto start = Clock::now();
  Process launch({BinDir() + "/firefleet", "launch", "--agents", "4", "--domain", "219",
                  "--quiet", "--bin-dir", bin, "--logs", dir + "/logs"},
                 dir + "/launch.log");
  ASSERT_TRUE(launch.Wait(20000)) << "launch still runs 20 s after its agents failed";
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 10.0);
  testing::CleanSharedMemory();
  EXPECT_FALSE(launch.exited_ok());
  const std::string log = launch.log();
  const std::string error_line = [&] {
    for (const std::string& line : Lines(log)) {
      if (line.rfind("launch: error:", 0) == 0) return line;
    }
    return std::string();
  }();
  ASSERT_FALSE(error_line.empty()) << log;
  EXPECT_NE(error_line.find("'uav_agent: error: this agent cannot start'"), std::string::npos)
      << error_line;
  EXPECT_NE(error_line.find(dir + "/logs"), std::string::npos) << error_line;
}

TEST(DdsRuntime, LateAgentIsWaitedForAndTheDigestMatches) {
  const World w{4, 0, 1};
  const int domain = 204;
  const Timeouts t;
  const std::string dir = testing::TestDir("late-agent");
  Observer observer(domain);
  Process station(StationArgs(w, domain), dir + "/station.log");
  std::vector<std::unique_ptr<Process>> agents;
  for (int k = 0; k < 3; ++k) {
    agents.push_back(std::make_unique<Process>(AgentArgs(w, k, domain, t),
                                               dir + "/agent" + std::to_string(k) + ".log"));
  }
  Process server(ServerArgs(w, domain, t, dir + "/server.json"), dir + "/server.log");
  std::this_thread::sleep_for(std::chrono::seconds(3));
  // The world has not started without agent 3.
  EXPECT_EQ(observer.Poll(), -1);
  agents.push_back(
      std::make_unique<Process>(AgentArgs(w, 3, domain, t), dir + "/agent3.log"));
  ASSERT_TRUE(server.Wait(120000)) << "fire_server did not finish";
  ASSERT_TRUE(server.exited_ok()) << server.log();
  const nlohmann::json e = ReadJson(dir + "/server.json").at("episodes").at(0);
  ExpectSameEpisode(e, InProcess(w));
  EXPECT_EQ(e.at("joined").get<int>(), 4);
  EXPECT_EQ(e.at("missed_commands").get<int>(), 0);
  EXPECT_GE(e.at("discovery_s").get<double>(), 1.5);
}

TEST(DdsRuntime, BaseStationKilledWhileAgentsWaitThenRestarted) {
  const World w{4, 1, 3};
  const int domain = 205;
  Timeouts t;
  t.beacon_wait = 500;
  t.refill_wait = 200;
  t.command_timeout = 3000;
  const std::string dir = testing::TestDir("station-restart");
  Observer observer(domain);
  auto station = std::make_unique<Process>(StationArgs(w, domain, dir), dir + "/station1.log");
  std::vector<std::unique_ptr<Process>> agents;
  for (int k = 0; k < w.agents; ++k) {
    agents.push_back(std::make_unique<Process>(AgentArgs(w, k, domain, t, dir),
                                               dir + "/agent" + std::to_string(k) + ".log"));
  }
  Process server(ServerArgs(w, domain, t, dir + "/server.json"), dir + "/server.log");
  ASSERT_GE(observer.WaitForTau(1, 60000), 1) << server.log();
  station->Kill();
  testing::CleanSharedMemory();
  // Wait until some agent reports that it waits for a refill, then a little longer.
  const auto deadline = Clock::now() + std::chrono::seconds(60);
  bool waiting = false;
  while (!waiting && Clock::now() < deadline && server.running()) {
    observer.Poll();
    for (const msg::AgentStatus& s : observer.statuses()) waiting = waiting || s.needs_refill();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(waiting) << "no agent ran out of retardant";
  std::this_thread::sleep_for(std::chrono::seconds(2));
  const double restart_wall_s =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  Process station2(StationArgs(w, domain, dir), dir + "/station2.log");
  ASSERT_TRUE(server.Wait(180000)) << "fire_server did not finish";
  ASSERT_TRUE(server.exited_ok()) << server.log();
  ASSERT_TRUE(station2.Wait(10000));

  long long hover = 0;
  const std::regex stats(R"((\d+) refills, (\d+) hover steps)");
  for (auto& a : agents) {
    ASSERT_TRUE(a->Wait(10000));
    std::smatch m;
    const std::string log = a->log();
    ASSERT_TRUE(std::regex_search(log, m, stats)) << log;
    hover += std::stoll(m[2]);
  }
  // Lock-step: the agents wait for the restarted station (its predecessor was heard until the
  // kill, and the new one is bound after the old one's silence), so nobody hovers and the
  // episode is exactly the in-process one.
  EXPECT_EQ(hover, 0) << "lock-step agents should wait for the station, not hover";
  const nlohmann::json e = ReadJson(dir + "/server.json").at("episodes").at(0);
  ExpectSameEpisode(e, InProcess(w));
  ExpectExactOrCounted(dir, e, InProcess(w));
  // The structured events: refills applied by the agents after the restart, each one a grant
  // the (one and only) station process wrote; the grants after the kill came from station2.
  const std::vector<nlohmann::json> ev = events::ReadEventsInDir(dir);
  const int refilled = events::CountEvents(ev, "refilled");
  const int granted = events::CountEvents(ev, "granted", "base_station");
  EXPECT_GT(refilled, 0) << "the restarted station should have refilled agents";
  EXPECT_GE(granted, refilled);
  int granted_after_restart = 0;
  for (const nlohmann::json& e : ev) {
    if (e.at("event") == "granted" && e.at("wall_s").get<double>() > restart_wall_s) {
      ++granted_after_restart;
    }
  }
  EXPECT_GT(granted_after_restart, 0) << "station2 granted nothing";
}

TEST(DdsRuntime, RogueCommandsChangeNothing) {
  const World w{4, 0, 1};
  const int domain = 206;
  Timeouts t;
  t.radio = "relay";  // fire_server reads beacons, so the rogue's forged ones reach it
  const std::string dir = testing::TestDir("rogue");
  Observer observer(domain);
  dds::Writer<msg::AgentCommand> rogue(observer.participant(), dds::kCommandTopic,
                                       dds::kCommandWriterQos);
  // Beacons claiming to be the real agents, far away: relayed, they would change every agent's
  // nearest-agent choice.
  dds::Writer<msg::Beacon> rogue_beacons(observer.participant(), dds::kBeaconTopic,
                                         dds::kBeaconQos);
  Process station(StationArgs(w, domain), dir + "/station.log");
  std::vector<std::unique_ptr<Process>> agents;
  for (int k = 0; k < w.agents; ++k) {
    agents.push_back(std::make_unique<Process>(AgentArgs(w, k, domain, t),
                                               dir + "/agent" + std::to_string(k) + ".log"));
  }
  Process server(ServerArgs(w, domain, t, dir + "/server.json"), dir + "/server.log");
  ASSERT_GE(observer.WaitForTau(0, 60000), 0) << server.log();
  auto send = [&](std::uint32_t id, std::uint32_t episode, std::int64_t tau, int dx, int dy) {
    msg::AgentCommand c;
    c.agent_id(id);
    c.episode(episode);
    c.tau(tau);
    c.dx(static_cast<std::int16_t>(dx));
    c.dy(static_cast<std::int16_t>(dy));
    c.drop(true);
    rogue.Write(c);
  };
  int sent = 0;
  while (server.running()) {
    const std::int64_t tau = observer.Poll();
    const std::uint32_t k = static_cast<std::uint32_t>(sent % w.agents);
    send(1000 + k, 0, tau, 1, 1);        // unknown agent id
    send(k, 0, std::max<std::int64_t>(0, tau - 3), -1, 0);  // stale step
    send(k, 0, tau, 40, -3000);          // huge move
    send(k, 9, tau, 0, 1);               // another episode
    send(k, 0, tau, 0, 1);               // a plausible command from a non-owner
    rogue_beacons.Write(dds::ToBeacon(static_cast<int>(k), 0, tau, {k == 0 ? -40 : 60, 60}));
    rogue_beacons.Write(dds::ToBeacon(static_cast<int>(k), 0, tau + 5, {1, 1}));  // future step
    sent += 5;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_TRUE(server.exited_ok()) << server.log();
  ASSERT_GT(sent, 100);
  const nlohmann::json j = ReadJson(dir + "/server.json");
  const nlohmann::json& e = j.at("episodes").at(0);
  ExpectSameEpisode(e, InProcess(w));
  EXPECT_GT(e.at("rejected").get<int>(), 0);
  const std::string rejects = j.at("rejects").get<std::string>();
  // The rogue speaks for every agent id: once it has spoken for a second one, fire_server bans
  // it, and its later samples count as not_owner whatever they hold (so stale or wild commands
  // need not show their own reasons).
  for (const char* reason : {"unknown_agent", "not_owner", "future_tau"}) {
    EXPECT_NE(rejects.find(reason), std::string::npos) << reason << " not in " << rejects;
  }
  EXPECT_NE(server.log().find("a forger; everything it sends is dropped"), std::string::npos)
      << server.log();
}

// A hostile participant without DDS Security: once the fleet is ready it floods every topic
// -- fire_server's (camera and fused step input in every partition, radio frame, alert, tick,
// forest, result),
// base_station's (grants, info), the agents' (status, command, beacon, refill request, pose) --
// with forged samples for the current, past and future steps, every id and wild values, until
// the run ends. Every node binds each topic to its owner (the roster, dds::SourceBinding), so
// the launched episode still ends with the in-process digest, nobody is driven out (no exit,
// no respawn) and the forgeries are counted as rejections.
// `radio`: relay (fire_server collects the beacons), direct (agents hear each other's) or fused
// (fire_server sends each agent one step input).
void FloodEveryTopic(const std::string& radio, int domain) {
  const World w{4, 2, 7};  // limited tanks: refill requests and grants are flooded too
  const std::string dir = testing::TestDir("hostile-" + radio);
  Observer observer(domain);  // the honest clock: the rogue forges ticks too
  dds::ParticipantOptions ro;
  ro.domain_id = domain;
  ro.name = "fire_server";  // a name proves nothing
  dds::Participant rogue(ro);
  std::vector<std::unique_ptr<dds::Writer<msg::CameraImage>>> cameras;
  for (int k = 0; k < w.agents; ++k) {
    cameras.push_back(std::make_unique<dds::Writer<msg::CameraImage>>(
        rogue, dds::kCameraTopic, dds::kCameraQos, dds::CameraPartition(k)));
  }
  std::vector<std::unique_ptr<dds::Writer<msg::StepInput>>> inputs;
  for (int k = 0; k < w.agents; ++k) {
    inputs.push_back(std::make_unique<dds::Writer<msg::StepInput>>(
        rogue, dds::kStepInputTopic, dds::kStepInputQos, dds::CameraPartition(k)));
  }
  dds::Writer<msg::RadioFrame> frames(rogue, dds::kRadioFrameTopic, dds::kRadioFrameQos);
  dds::Writer<msg::FireAlert> alerts(rogue, dds::kFireAlertTopic, dds::kFireAlertQos);
  dds::Writer<msg::WorldTick> ticks(rogue, dds::kTickTopic, dds::kTickQos);
  dds::Writer<msg::ForestFrame> forests(rogue, dds::kForestTopic, dds::kForestQos);
  dds::Writer<msg::EpisodeResult> results(rogue, dds::kResultTopic, dds::kResultQos);
  dds::Writer<msg::RefillGrant> grants(rogue, dds::kRefillGrantTopic, dds::kRefillQos);
  dds::Writer<msg::StationInfo> infos(rogue, dds::kStationInfoTopic, dds::kStationInfoQos);
  dds::Writer<msg::AgentStatus> statuses(rogue, dds::kStatusTopic, dds::kStatusQos);
  dds::Writer<msg::AgentCommand> commands(rogue, dds::kCommandTopic, dds::kCommandWriterQos);
  dds::Writer<msg::Beacon> beacons(rogue, dds::kBeaconTopic, dds::kBeaconQos);
  dds::Writer<msg::RefillRequest> requests(rogue, dds::kRefillRequestTopic, dds::kRefillQos);
  dds::Writer<msg::RobotPose> poses(rogue, dds::kPoseTopic, dds::kPoseQos);

  // A tool binds fire_server's topics as the agents do: the first result it shows is the run's,
  // not one of the rogue's many (f 1, no digest).
  Process echo({BinDir() + "/firefleet", "topic", "echo", dds::kResultTopic, "--count", "1",
                "--domain", std::to_string(domain)},
               dir + "/echo.log");
  Process launch({BinDir() + "/firefleet", "launch", "--forest", "20", "--fires", "2", "--agents",
                  std::to_string(w.agents), "--capacity", std::to_string(w.capacity), "--seed",
                  std::to_string(w.seed), "--radio", radio, "--domain", std::to_string(domain),
                  "--quiet", "--logs", dir, "--json", dir + "/launch.json"},
                 dir + "/launch.log");
  ASSERT_GE(observer.WaitForTau(1, 90000), 1) << launch.log();
  // The flood starts once the tool has bound fire_server's topics: it binds the participant it
  // hears first, and a rogue heard before the owner would be bound instead (docs/security.md:
  // only DDS Security prevents that).
  for (int i = 0; i < 500 && echo.log().find("bound fire_server's topics") == std::string::npos;
       ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }

  // A plausible world to forge from: real-looking images and forests.
  core::WorldConfig c;
  c.forest.height = c.forest.width = 20;
  c.fires = 2;
  c.agents = w.agents;
  const core::World fake(c, 999);
  std::mt19937 rng(5);
  long long bursts = 0;
  while (launch.running()) {
    const std::int64_t tau = observer.Poll();
    for (const std::int64_t t : {tau, tau + 1, tau + 7, std::max<std::int64_t>(0, tau - 2)}) {
      for (int k = 0; k < w.agents; ++k) {
        const core::Vec2i p{static_cast<int>(rng() % 20), static_cast<int>(rng() % 20)};
        cameras[k]->Write(dds::ToCameraImage(k, 0, t, p, fake.Camera(k)));
        std::vector<msg::BeaconPosition> forged(static_cast<std::size_t>(w.agents));
        for (int j = 0; j < w.agents; ++j) {
          forged[static_cast<std::size_t>(j)].agent_id(static_cast<std::uint32_t>(j));
          forged[static_cast<std::size_t>(j)].x(static_cast<int>(rng() % 20));
        }
        inputs[k]->Write(dds::ToStepInput(dds::ToCameraImage(k, 0, t, p, fake.Camera(k)), forged));
        statuses.Write([&] {
          msg::AgentStatus st;
          st.agent_id(k);
          st.tau(t);
          st.ready(true);
          st.tank(99);
          return st;
        }());
        commands.Write(dds::ToCommand(k, 0, t, core::Decision{core::Move::kUpRight, true, false}));
        beacons.Write(dds::ToBeacon(k, 0, t, {p.x - 30, p.y + 40}));
        msg::RefillRequest req;
        req.agent_id(k);
        req.request_seq(1000 + static_cast<std::uint32_t>(bursts));
        req.tau(t);
        requests.Write(req);
        for (std::uint32_t seq = 1; seq <= 3; ++seq) {
          msg::RefillGrant g;
          g.agent_id(k);
          g.request_seq(seq);
          g.granted(true);
          g.amount(50);
          grants.Write(g);
        }
        msg::RobotPose pose;
        pose.agent_id(k);
        pose.tau(t);
        pose.x(1e9);
        pose.y(-0.5);
        poses.Write(pose);
      }
      msg::RadioFrame f;
      f.tau(t);
      for (int k = 0; k < w.agents; ++k) {
        msg::BeaconPosition b;
        b.agent_id(k);
        b.x(static_cast<int>(rng() % 20));
        b.y(static_cast<int>(rng() % 20));
        f.beacons().push_back(b);
      }
      frames.Write(f);
      msg::WorldTick tick;
      tick.tau(t + 1000);
      tick.agents(w.agents);
      ticks.Write(tick);
      forests.Write(dds::ToForestFrame(0, t, fake.forest()));
    }
    msg::FireAlert alert;
    alert.qx(-1e6);
    alert.qy(3.0);
    alerts.Write(alert);
    msg::EpisodeResult r;
    r.last(true);
    r.f(1.0);
    results.Write(r);
    msg::StationInfo info;
    info.x(19);
    info.y(0);
    infos.Write(info);
    ++bursts;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(launch.Wait(10000));
  ASSERT_TRUE(launch.exited_ok()) << launch.log();
  ASSERT_GT(bursts, 20) << "the flood ran too briefly to mean anything";
  const nlohmann::json j = ReadJson(dir + "/launch.json");
  ExpectSameEpisode(j, InProcess(w));
  EXPECT_TRUE(j.at("exits").empty()) << j.at("exits").dump();
  EXPECT_GT(j.at("rejected").get<int>(), 0);
  ASSERT_TRUE(echo.Wait(10000)) << echo.log();
  {
    std::istringstream lines(echo.log());
    std::string line, shown;
    while (std::getline(lines, line)) {
      if (!line.empty() && line[0] == '{') shown = line;
    }
    ASSERT_FALSE(shown.empty()) << echo.log();
    const nlohmann::json r = nlohmann::json::parse(shown);
    EXPECT_EQ(r.at("forest_digest"), j.at("forest_digest")) << shown;
    EXPECT_NE(echo.log().find("not from the topic's owner"), std::string::npos) << echo.log();
  }
  // fire_server's own rejections (the relay also checks the beacons' steps).
  std::vector<const char*> reasons = {"not_owner"};
  if (radio == "relay") reasons.push_back("future_tau");
  for (const char* reason : reasons) {
    EXPECT_NE(j.at("rejects").get<std::string>().find(reason), std::string::npos)
        << reason << " not in " << j.at("rejects");
  }
  // fire_server and base_station caught the rogue speaking for a second agent id and dropped
  // everything it sent from then on; with direct radio every agent did too (beacons).
  EXPECT_EQ(j.at("events").value("banned", 0), radio == "direct" ? 2 + w.agents : 2)
      << j.at("events").dump();
  // Each node reports what it refused, by reason, in the launch JSON.
  const nlohmann::json& node_rejects = j.at("node_rejects");
  EXPECT_EQ(node_rejects.size(), static_cast<std::size_t>(w.agents + 2)) << node_rejects.dump();
  for (int k = 0; k < w.agents; ++k) {
    EXPECT_NE(node_rejects.value("uav_agent_" + std::to_string(k), "").find("not_owner"),
              std::string::npos)
        << node_rejects.dump();
  }
  // Every agent and the station refused samples too (their logs).
  const std::string station_log = testing::ReadFile(dir + "/base_station.log");
  EXPECT_NE(station_log.find("not_owner"), std::string::npos) << station_log;
  for (int k = 0; k < w.agents; ++k) {
    const std::string log = testing::ReadFile(dir + "/uav_agent_" + std::to_string(k) + ".log");
    EXPECT_NE(log.find("not_owner"), std::string::npos) << "agent " << k << ": " << log;
  }
}

TEST(DdsRuntime, HostileFloodOnEveryTopicChangesNothing) { FloodEveryTopic("relay", 213); }

TEST(DdsRuntime, HostileFloodWithDirectRadioChangesNothing) { FloodEveryTopic("direct", 200); }

TEST(DdsRuntime, HostileFloodWithFusedRadioChangesNothing) { FloodEveryTopic("fused", 48); }

}  // namespace
}  // namespace firefleet
