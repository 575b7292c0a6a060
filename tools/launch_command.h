// firefleet launch as a function: the options of its command line beside the world's, and the
// run itself, for the commands that launch fleets of their own (bench-dds) without writing
// launch's argv.
#pragma once

#include <string>
#include <vector>

#include "runtime/cli/world_options.h"
#include "runtime/dds/participant.h"

namespace firefleet::tools {

// launch's own options (its --help says each one's meaning).
struct LaunchOptions {
  dds::ParticipantOptions dds;
  int episodes = 1;
  int tau_period_ms = 0;
  int beacon_wait_ms = 0;     // 0 = scaled with the number of agents
  int command_timeout_ms = 0;  // 0 = derived from the beacon wait
  int join_timeout_ms = 120000;
  int wait_viewers = 0;
  int stock = -1;
  std::string bin_dir;
  std::string log_dir;
  std::string discovery = "auto";  // simple | server | auto
  bool discovery_server = false;     // --discovery-server: the same as --discovery server
  int discovery_port = 0;            // 0 = 11811 + domain id
  bool quiet = false;
  std::string radio = "fused";
  std::vector<std::string> on_exit;  // ROLE=POLICY
  bool checkpoint = true;            // false: --no-checkpoint
  // Robots (docs/robots.md): an arena and a vehicle make the run tracked.
  std::string arena;
  std::string vehicle;        // "" = unicycle with an arena, lattice without
  double time_scale = 1.0;
  double arrival_timeout_s = -1.0;
  double pose_noise = 0.0;
  double heading_noise = 0.0;
  double actuation_noise = 0.0;
};

// Runs the launch of `world` (after FinishWorldOptions) with `options`, as `firefleet launch`
// does after parsing: checks the options, runs the fleet, prints the outcome on stdout and
// writes world.json. Returns the exit status.
int RunLaunch(const cli::CommonOptions& world, const LaunchOptions& options);

}  // namespace firefleet::tools
