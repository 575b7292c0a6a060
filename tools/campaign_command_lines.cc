#include "tools/campaign_command_lines.h"

namespace firefleet::tools {

core::WorldConfig CellWorld(const cli::CommonOptions& world, int capacity) {
  core::WorldConfig config = world.world;
  if (capacity >= 0) config.capacity = capacity;
  return config;
}

cli::FleetTimings CellTimings(const cli::CommonOptions& world, const CellProcessSettings& s) {
  return cli::DeriveTimings({.agents = world.world.agents,
                             .radio = s.radio,
                             .tau_period_ms = s.tau_period_ms,
                             .faults = true,
                             .capped_radio = s.capped_radio});
}

CellCommandLines MakeCellCommandLines(const cli::CommonOptions& world,
                                      const CellProcessSettings& s) {
  cli::CommonOptions cell = world;
  cell.world.capacity = CellWorld(world, s.capacity).capacity;
  cell.seed = s.seed;
  cli::FleetSettings settings;
  settings.radio = s.radio;
  settings.tau_period_ms = s.tau_period_ms;
  settings.dds.domain_id = s.domain;
  settings.result_json = s.json;
  settings.checkpoint = s.checkpoint;
  settings.events_dir = s.events_dir;
  settings.verbose_agents = true;
  return cli::PlanFleet(cell, CellTimings(world, s), settings);
}

}  // namespace firefleet::tools
