// uav_agent: the onboard process of one UAV (see uav_agent.h).
#include <cstdio>
#include <cstdlib>

#include "runtime/cli/node_command_lines.h"
#include "runtime/cli/log.h"
#include "runtime/core/check.h"
#include "runtime/core/robots/arena.h"
#include "runtime/dds/dds_options.h"
#include "runtime/dds/stop_signal.h"
#include "runtime/events/event_log.h"
#include "uav_agent/uav_agent.h"

namespace {

namespace po = boost::program_options;
namespace cli = firefleet::cli;
using firefleet::uav_agent::UavAgent;
using firefleet::uav_agent::UavAgentOptions;

int Main(int argc, char** argv) {
  firefleet::cli::UavAgentCommandLine c;
  po::options_description desc("uav_agent options");
  firefleet::cli::AddOptions(desc, c);
  po::variables_map vm;
  if (!firefleet::cli::ParseCommandLine(
          argc, argv, desc,
          "usage: uav_agent --id K [options]\n"
          "One UAV: reads its camera image, the fire alert and the beacons, sends its commands\n"
          "to fire_server and asks base_station for refills.",
          vm)) {
    return 0;
  }
  // --verbose is --log-level debug (the episodes, discovery and the end-of-run summary).
  cli::SetLogLevel(c.verbose ? cli::LogLevel::kDebug : cli::ParseLogLevel(c.log_level));
  cli::FinishWorldOptions(c.world);
  const firefleet::core::WorldConfig& w = c.world.world;
  UavAgentOptions o;
  o.id = c.id;
  o.agents = w.agents;
  o.policy = c.world.policy;
  o.model = c.world.model;
  o.capacity = w.capacity;
  o.u_limit = w.u_limit;
  o.refill = w.refill;
  o.bounds = w.bounds;
  o.world_match = cli::MatchText(c.world);
  o.radio = firefleet::dds::ParseRadio(c.radio);
  o.beacon_wait_ms = c.beacon_wait_ms;
  o.peer_timeout_ms = c.peer_timeout_ms;
  o.refill_wait_ms = c.refill_wait_ms;
  o.station_timeout_ms = c.station_timeout_ms;
  o.lock_step = !c.paced;
  o.resend_ms = c.resend_ms;
  o.join_timeout_ms = c.join_timeout_ms;
  o.idle_timeout_ms = c.idle_timeout_ms;
  o.events = c.events;
  o.vehicle = firefleet::core::robots::ParseVehicleKind(c.vehicle);
  o.forest_side = w.forest.height;
  o.station = w.station;
  o.time_scale = c.time_scale;
  o.pose_wait_ms = c.pose_wait_ms;
  o.noise.pose_xy = c.pose_noise;
  o.noise.pose_theta = c.heading_noise;
  o.noise.seed = c.noise_seed;
  o.dds = c.dds;
  const bool tracked = o.vehicle != firefleet::core::robots::VehicleKind::kLattice;
  if (tracked) {
    if (c.arena.empty()) throw firefleet::Error("--vehicle " + c.vehicle + " needs --arena FILE");
    o.arena = firefleet::core::robots::LoadArenaFile(c.arena);
  }
  firefleet::core::robots::SetActuationNoise(o.noise, c.actuation_noise, o.arena.vehicle);

  firefleet::dds::StopSignal stop;  // before any DDS thread exists
  UavAgent agent(o);
  const auto stats = agent.Run(stop.flag());
  // What this node refused, by reason, for the tools (firefleet launch's JSON).
  firefleet::events::EventLog(o.events, "uav_agent_" + std::to_string(o.id))
      .Emit("rejects", {{"total", stats.rejected}, {"by_reason", agent.RejectSummary()}});
  {
    const bool notable = stats.rejected > 0 || stats.deviations > 0 || tracked;
    cli::Log(notable ? cli::LogLevel::kInfo : cli::LogLevel::kDebug,
                 "uav_agent %d: %lld steps, %lld deviations, %lld stale beacons, %lld refills, "
                 "%lld hover steps, %lld control steps (%lld without every peer's last pose), "
                 "rejected: %s\n",
                 o.id, static_cast<long long>(stats.steps),
                 static_cast<long long>(stats.deviations),
                 static_cast<long long>(stats.stale_beacons),
                 static_cast<long long>(stats.refills), static_cast<long long>(stats.hover_steps),
                 static_cast<long long>(stats.control_steps),
                 static_cast<long long>(stats.late_control_steps), agent.RejectSummary().c_str());
  }
  if (stats.finished) {
    // The run is over (the last result arrived and our last command was acknowledged). Leave
    // without tearing the participant down: when a whole fleet deletes its participants at the
    // same moment, Fast DDS 2.9 in the processes still running can abort in
    // PDP::check_remote_participant_liveliness (assertion GUID_t::unknown() != m_guid: a
    // remote participant's lease check racing with its removal). Seen with 50 and 100 agents.
    // The others forget this participant when its lease ends; `firefleet launch` cleans the
    // shared-memory segments it leaves (`fastdds shm clean`).
    std::fflush(stdout);
    std::fflush(stderr);
    std::_Exit(0);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return firefleet::dds::RunMain("uav_agent", Main, argc, argv);
}
