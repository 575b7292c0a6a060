#include "runtime/cli/fleet_plan.h"

#include <algorithm>

#include "runtime/dds/convert.h"

namespace firefleet::cli {

namespace {

// A deployment's waits (launch): they grow with the fleet.
FleetTimings DeploymentTimings(const TimingInputs& in) {
  FleetTimings t;
  const bool relayed = dds::ParseRadio(in.radio) != dds::Radio::kDirect;  // relay or fused
  // Beacon re-broadcasts recover lost beacons (and, relayed, lost frames). Direct, with C agents
  // every re-broadcast costs C deliveries, so they get rarer as the fleet grows (C = 10: 90 ms,
  // 50: 250 ms, 100: 450 ms); relayed, one costs one delivery.
  t.resend_ms = relayed ? 50 : 50 + 4 * in.agents;
  // Beyond 50 agents every step waits longer for the slowest of them (2 cores: a 200-agent step
  // took up to seconds, and with 650 ms 58 commands came after the server had given up on them,
  // so the run left `sim`): 10 ms more per agent over 50.
  t.beacon_wait_ms = in.beacon_wait_ms > 0
                         ? in.beacon_wait_ms
                         : 500 + 3 * t.resend_ms + 10 * std::max(0, in.agents - 50);
  t.refill_wait_ms = 500;
  t.command_timeout_ms = in.command_timeout_ms > 0
                             ? in.command_timeout_ms
                             : 2 * (t.beacon_wait_ms + t.refill_wait_ms) + 1000;
  t.agent_timeout_ms = t.command_timeout_ms + 1000;
  t.peer_timeout_ms = 4 * t.beacon_wait_ms;
  // Almost the agents' own wait: under loss a beacon can be late because its agent's image
  // needed a repair.
  t.radio_wait_ms = std::max(0, t.beacon_wait_ms - 150);
  return t;
}

// A fault study's waits (the campaign): long, so that a lost, late or stopped message costs
// time and not the episode.
FleetTimings FaultStudyTimings(const TimingInputs& in) {
  FleetTimings t;
  // Paced: an agent waits for beacons at most 2/5 of a step, the relay 3/4 of that.
  const bool paced = in.tau_period_ms > 0;
  t.beacon_wait_ms = in.beacon_wait_ms > 0 ? in.beacon_wait_ms
                     : paced               ? std::clamp(in.tau_period_ms * 2 / 5, 20, 1000)
                                           : 1000;
  t.radio_wait_ms = paced ? t.beacon_wait_ms * 3 / 4 : t.beacon_wait_ms - 150;
  // Beacon repeats while waiting: every 50 ms (uav_agent's default); through a capped radio at
  // most one repeat per step, or the repeats themselves fill the link (10 agents x 9 peers x 20
  // repeats/s x ~110 B is four times 64 kbit/s).
  t.resend_ms = in.capped_radio ? 400 : 50;
  t.refill_wait_ms = 1000;
  t.peer_timeout_ms = 12000;
  t.command_timeout_ms = in.command_timeout_ms > 0 ? in.command_timeout_ms : 5000;
  t.agent_timeout_ms = 10000;
  return t;
}

}  // namespace

FleetTimings DeriveTimings(const TimingInputs& in) {
  FleetTimings t = in.faults ? FaultStudyTimings(in) : DeploymentTimings(in);
  t.join_timeout_ms = in.join_timeout_ms;
  return t;
}

std::string EventsFile(const std::string& events_dir, const std::string& node) {
  return events_dir.empty() ? std::string() : events_dir + "/" + node + ".events.jsonl";
}

namespace {

FireServerCommandLine PlanServer(const CommonOptions& world, const FleetTimings& t,
                                 const FleetSettings& s) {
  FireServerCommandLine server;
  server.world = world;
  server.world.json = s.result_json;
  server.dds = s.dds;
  server.episodes = s.episodes;
  server.radio = s.radio;
  server.radio_wait_ms = t.radio_wait_ms;
  server.tau_period_ms = s.tau_period_ms;
  server.command_timeout_ms = t.command_timeout_ms;
  server.agent_timeout_ms = t.agent_timeout_ms;
  server.join_timeout_ms = t.join_timeout_ms;
  server.checkpoint = s.checkpoint;
  server.progress = s.progress;
  server.wait_viewers = s.wait_viewers;
  if (s.robots.vehicle != "lattice") {
    server.poses = "tracked";
    server.arena = s.robots.arena;
    server.arrival_timeout_s = s.robots.arrival_timeout_s;
  }
  server.events = EventsFile(s.events_dir, "fire_server");
  return server;
}

BaseStationCommandLine PlanStation(const CommonOptions& world, const FleetSettings& s) {
  BaseStationCommandLine station = StationCommandLine(world);
  // A grant fills the tank (an unlimited tank never asks; the station still wants >= 1).
  station.capacity = std::max(1, world.world.capacity);
  station.stock = s.stock;
  station.dds = s.dds;
  station.events = EventsFile(s.events_dir, "base_station");
  return station;
}

UavAgentCommandLine PlanAgent(const CommonOptions& world, int id, const FleetTimings& t,
                              const FleetSettings& s) {
  UavAgentCommandLine a = AgentCommandLine(world, id);
  a.radio = s.radio;
  a.beacon_wait_ms = t.beacon_wait_ms;
  a.resend_ms = t.resend_ms;
  a.peer_timeout_ms = t.peer_timeout_ms;
  a.refill_wait_ms = t.refill_wait_ms;
  a.join_timeout_ms = t.join_timeout_ms;
  a.paced = s.tau_period_ms > 0;
  a.verbose = s.verbose_agents;
  a.vehicle = s.robots.vehicle;
  if (s.robots.vehicle != "lattice") a.arena = s.robots.arena;
  a.time_scale = s.robots.time_scale;
  a.pose_noise = s.robots.pose_noise;
  a.heading_noise = s.robots.heading_noise;
  a.actuation_noise = s.robots.actuation_noise;
  a.noise_seed = s.robots.noise_seed;
  a.dds = s.dds;
  a.events = EventsFile(s.events_dir, "uav_agent_" + std::to_string(id));
  return a;
}

}  // namespace

FleetPlan PlanFleet(const CommonOptions& world, const FleetTimings& timings,
                    const FleetSettings& settings) {
  FleetPlan plan;
  plan.server = PlanServer(world, timings, settings);
  plan.station = PlanStation(world, settings);
  for (int k = 0; k < world.world.agents; ++k) {
    plan.agents.push_back(PlanAgent(world, k, timings, settings));
  }
  return plan;
}

}  // namespace firefleet::cli
