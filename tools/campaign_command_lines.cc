#include "tools/campaign_command_lines.h"

namespace firefleet::tools {

core::WorldConfig CellWorld(const cli::CommonOptions& world, int capacity) {
  core::WorldConfig config = world.world;
  if (capacity >= 0) config.capacity = capacity;
  return config;
}

CellCommandLines MakeCellCommandLines(const cli::CommonOptions& world,
                                      const CellProcessSettings& s) {
  const core::WorldConfig config = CellWorld(world, s.capacity);
  CellCommandLines lines;

  cli::FireServerCommandLine& server = lines.server;
  server.world = world;
  server.world.world.capacity = config.capacity;
  server.world.seed = s.seed;
  server.world.json = s.json;
  server.dds.domain_id = s.domain;
  server.command_timeout_ms = 5000;
  server.agent_timeout_ms = 10000;
  server.join_timeout_ms = 60000;
  server.checkpoint = s.checkpoint;
  // The relay waits for a late beacon almost as long as the agents would.
  server.radio = s.radio;
  server.radio_wait_ms = s.radio_wait_ms;
  server.tau_period_ms = s.tau_period_ms;
  const auto events_file = [&](const std::string& node) {
    return s.events_dir.empty() ? std::string() : s.events_dir + "/" + node + ".events.jsonl";
  };
  server.events = events_file("fire_server");

  lines.station = cli::StationCommandLine(world);
  cli::BaseStationCommandLine& station = lines.station;
  if (config.capacity > 0) station.capacity = config.capacity;  // a grant fills the tank
  station.dds.domain_id = s.domain;
  station.events = events_file("base_station");

  for (int k = 0; k < config.agents; ++k) {
    cli::UavAgentCommandLine a = cli::AgentCommandLine(server.world, k);
    a.radio = s.radio;
    a.beacon_wait_ms = s.beacon_wait_ms;
    a.peer_timeout_ms = 12000;
    a.refill_wait_ms = 1000;
    a.paced = s.tau_period_ms > 0;
    a.resend_ms = s.resend_ms;
    a.verbose = true;
    a.dds.domain_id = s.domain;
    a.events = events_file("uav_agent_" + std::to_string(k));
    lines.agents.push_back(a);
  }
  return lines;
}

}  // namespace firefleet::tools
