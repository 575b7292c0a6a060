// uav_agent as a process: its command line turned into UavAgentOptions, the run with a clean
// stop on SIGINT/SIGTERM and the end-of-run summary. The main only parses (uav_agent/main.cc).
#pragma once

#include "runtime/cli/node_command_lines.h"
#include "uav_agent/uav_agent.h"

namespace firefleet::uav_agent {

// The options of a parsed command line (world checked, arena loaded). Throws firefleet::Error
// naming the bad option.
UavAgentOptions OptionsOf(cli::UavAgentCommandLine& c);

// Flies until the last result, an idle timeout or a signal; logs the summary. Returns the exit
// status (0). A finished fleet member leaves with _Exit (see node.cc).
int RunNode(cli::UavAgentCommandLine& c);

}  // namespace firefleet::uav_agent
