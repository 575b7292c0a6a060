#include "uav_agent/node.h"

#include <cstdio>
#include <cstdlib>

#include "runtime/cli/log.h"
#include "runtime/core/check.h"
#include "runtime/core/robots/arena.h"
#include "runtime/dds/dds_options.h"
#include "runtime/dds/stop_signal.h"
#include "runtime/events/event_log.h"

namespace firefleet::uav_agent {

UavAgentOptions OptionsOf(cli::UavAgentCommandLine& c) {
  cli::FinishWorldOptions(c.world);
  UavAgentOptions o;
  o.id = c.id;
  o.world = c.world.world;
  o.policy = c.world.policy;
  o.model = c.world.model;
  o.world_match = cli::MatchText(c.world);
  o.radio = dds::ParseRadio(c.radio);
  o.beacon_wait_ms = c.beacon_wait_ms;
  o.peer_timeout_ms = c.peer_timeout_ms;
  o.refill_wait_ms = c.refill_wait_ms;
  o.station_timeout_ms = c.station_timeout_ms;
  o.lock_step = !c.paced;
  o.resend_ms = c.resend_ms;
  o.join_timeout_ms = c.join_timeout_ms;
  o.idle_timeout_ms = c.idle_timeout_ms;
  o.events = c.events;
  o.vehicle = core::robots::ParseVehicleKind(c.vehicle);
  o.time_scale = c.time_scale;
  o.pose_wait_ms = c.pose_wait_ms;
  o.noise.pose_xy = c.pose_noise;
  o.noise.pose_theta = c.heading_noise;
  o.noise.seed = c.noise_seed;
  o.dds = c.dds;
  if (o.vehicle != core::robots::VehicleKind::kLattice) {
    FIREFLEET_THROW_UNLESS(!c.arena.empty(), "--vehicle ", c.vehicle, " needs --arena FILE");
    o.arena = core::robots::LoadArenaFile(c.arena);
  }
  core::robots::SetActuationNoise(o.noise, c.actuation_noise, o.arena.vehicle);
  return o;
}

namespace {

void LogSummary(const UavAgentOptions& o, const UavAgentStats& stats, const std::string& rejects) {
  const bool notable = stats.rejected > 0 || stats.deviations > 0 ||
                       o.vehicle != core::robots::VehicleKind::kLattice;
  cli::Log(notable ? cli::LogLevel::kInfo : cli::LogLevel::kDebug,
           "uav_agent %d: %lld steps, %lld deviations, %lld stale beacons, %lld refills, "
           "%lld hover steps, %lld control steps (%lld without every peer's last pose), "
           "rejected: %s\n",
           o.id, static_cast<long long>(stats.steps), static_cast<long long>(stats.deviations),
           static_cast<long long>(stats.stale_beacons), static_cast<long long>(stats.refills),
           static_cast<long long>(stats.hover_steps), static_cast<long long>(stats.control_steps),
           static_cast<long long>(stats.late_control_steps), rejects.c_str());
}

}  // namespace

int RunNode(cli::UavAgentCommandLine& c) {
  // --verbose is --log-level debug (the episodes, discovery and the end-of-run summary).
  cli::SetLogLevel(c.verbose ? cli::LogLevel::kDebug : cli::ParseLogLevel(c.log_level));
  const UavAgentOptions o = OptionsOf(c);
  dds::StopSignal stop;  // before any DDS thread exists
  UavAgent agent(o);
  const UavAgentStats stats = agent.Run(stop.flag());
  // What this node refused, by reason, for the tools (firefleet launch's JSON).
  events::EventLog(o.events, "uav_agent_" + std::to_string(o.id))
      .Emit("rejects", {{"total", stats.rejected}, {"by_reason", agent.RejectSummary()}});
  LogSummary(o, stats, agent.RejectSummary());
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

}  // namespace firefleet::uav_agent
