// One deployment's processes, planned once: the command line of fire_server, base_station and
// every uav_agent (PlanFleet), and the waits they run with (DeriveTimings). `firefleet launch`,
// the campaign's cells, bench-dds (through launch) and the multi-process test harnesses start
// what this returns; none of them fills a node's command line by hand. The world side of each
// line comes from the world options (AgentCommandLine), the rest from FleetTimings and
// FleetSettings, so every process of a fleet runs the same world with the same waits.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "runtime/cli/node_command_lines.h"
#include "runtime/cli/world_options.h"
#include "runtime/dds/participant.h"

namespace firefleet::cli {

// The waits of one deployment, in ms; each goes to the process that waits.
struct FleetTimings {
  int beacon_wait_ms = 1000;      // uav_agent: longest wait for a step's beacons
  int radio_wait_ms = 850;        // fire_server (relay): longest wait for a step's beacons
  int resend_ms = 50;             // uav_agent: beacon repeats while waiting
  int refill_wait_ms = 500;       // uav_agent (paced): longest wait for a grant
  int peer_timeout_ms = 2000;     // uav_agent: a peer unheard this long is gone
  int command_timeout_ms = 2000;  // fire_server (lock-step): longest wait for a step's commands
  int agent_timeout_ms = 3000;    // fire_server: an agent silent this long is not waited for
  int join_timeout_ms = 60000;    // both: longest wait for discovery before the first step
};

// What the waits follow from.
struct TimingInputs {
  int agents = 10;
  std::string radio = "fused";  // fused | relay | direct (dds::ParseRadio)
  int tau_period_ms = 0;        // paced: one agent step every this many ms (0 = lock-step)
  // A fault study (the campaign): waits long enough to ride out lost, delayed and stopped
  // messages, and beacon waits that fit in a paced step. Otherwise a deployment's (launch):
  // waits that grow with the fleet.
  bool faults = false;
  bool capped_radio = false;    // faults: the agents' links are capped (one repeat per step)
  int beacon_wait_ms = 0;       // 0 = derived
  int command_timeout_ms = 0;   // 0 = derived
  int join_timeout_ms = 60000;
};

// The waits of a fleet (the one place their rules live; the reasons are beside each rule).
FleetTimings DeriveTimings(const TimingInputs& in);

// The simulated robots of a tracked deployment (docs/robots.md); the defaults fly the lattice.
struct FleetRobots {
  std::string vehicle = "lattice";  // lattice | unicycle (unicycle: fire_server tracks poses)
  std::string arena{};              // arena file, absolute ("" = none)
  double time_scale = 1.0;          // simulated s per wall s (0 = unpaced)
  double arrival_timeout_s = -1.0;  // fire_server: simulated s a step waits (-1 = the arena's)
  double pose_noise = 0.0;          // m
  double heading_noise = 0.0;       // rad
  double actuation_noise = 0.0;     // m/s on v
  std::uint64_t noise_seed = 0;     // robot K uses noise_seed + K
};

// Everything of a deployment besides its world and its waits.
struct FleetSettings {
  std::string radio = "fused";  // fused | relay | direct
  int tau_period_ms = 0;        // 0 = lock-step
  int episodes = 1;             // episode i uses seed + i
  dds::ParticipantOptions dds{};  // every process's DDS options (each node names itself)
  std::string result_json{};    // fire_server's result file ("" = none)
  std::string checkpoint{};     // fire_server's world checkpoint ("" = none)
  std::string events_dir{};     // each node writes <node>.events.jsonl here ("" = none)
  bool progress = false;        // fire_server's progress lines
  int wait_viewers = 0;         // fire_server: viewers to wait for before the first step
  bool verbose_agents = false;  // uav_agent --verbose
  int stock = -1;               // refills the station can grant (-1 = unlimited)
  FleetRobots robots{};
};

struct FleetPlan {
  FireServerCommandLine server;
  BaseStationCommandLine station;
  std::vector<UavAgentCommandLine> agents;  // agents[k] has id k
};

// The event file of `node` ("fire_server", "base_station", "uav_agent_3") in `events_dir`
// ("" when `events_dir` is).
std::string EventsFile(const std::string& events_dir, const std::string& node);

// Every process of the deployment of `world` (after FinishWorldOptions; its seed and capacity
// are the run's): fire_server runs `world` itself, each agent the world side of it
// (AgentCommandLine), the station grants a full tank.
FleetPlan PlanFleet(const CommonOptions& world, const FleetTimings& timings,
                    const FleetSettings& settings);

}  // namespace firefleet::cli
