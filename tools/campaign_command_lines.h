// The command lines of one campaign cell's processes (fire_server, base_station, one uav_agent
// per UAV): the fleet plan (runtime/cli/fleet_plan.h) of the campaign's world with the cell's
// seed and capacity and a fault study's waits, so the processes run the world the in-process
// reference runs (tests/tools/campaign_command_lines_test.cc).
#pragma once

#include <string>
#include <vector>

#include "runtime/cli/fleet_plan.h"
#include "runtime/core/world.h"

namespace firefleet::tools {

// What one cell starts its processes with, besides the world.
struct CellProcessSettings {
  long long seed = 0;
  int capacity = -1;  // the cell's --capacity (>= 0), or -1 for the campaign's
  int domain = 90;    // DDS domain of every process
  std::string radio{"relay"};
  int tau_period_ms = 0;      // 0 = lock-step
  bool capped_radio = false;  // the agents' links are capped (cli::TimingInputs)
  std::string checkpoint{};   // fire_server's world checkpoint file
  std::string json{};         // fire_server's result file
  std::string events_dir{};   // each node's <node>.events.jsonl goes here ("" = none)
};

using CellCommandLines = cli::FleetPlan;

// The world the cell runs: the campaign's (after FinishWorldOptions) with the cell's capacity.
core::WorldConfig CellWorld(const cli::CommonOptions& world, int capacity);

// The waits of a cell's processes (a fault study's, cli::DeriveTimings).
cli::FleetTimings CellTimings(const cli::CommonOptions& world,
                              const CellProcessSettings& settings);

// Every process of the cell gets the whole world of `world` (forest, fires, agents, policy,
// capacity, refill, p_spread, beta, delta_beta, u_limit, station, t_limit, starts, bounds) and
// `settings.seed`; `world` is the campaign's, after FinishWorldOptions.
CellCommandLines MakeCellCommandLines(const cli::CommonOptions& world,
                                      const CellProcessSettings& settings);

}  // namespace firefleet::tools
