// fire_server as a process: its command line turned into FireServerOptions, the run with a
// clean stop on SIGINT/SIGTERM, the result lines and the JSON document (--json). The main only
// parses (fire_server/main.cc).
#pragma once

#include <vector>

#include <nlohmann/json.hpp>

#include "fire_server/fire_server.h"
#include "runtime/cli/node_command_lines.h"

namespace firefleet::fire_server {

// The options of a parsed command line (world checked, arena loaded). Throws firefleet::Error
// naming the bad option.
FireServerOptions OptionsOf(cli::FireServerCommandLine& c);

// One episode as the JSON result carries it: the `sim` fields (cli::ToJson) and the server's
// own (rejected, missed commands, discovery, deviations; the tracked robots' counters).
nlohmann::json EpisodeJson(const ServerEpisode& e);

// Runs the node: every episode, then the result lines on stdout and the JSON document. Returns
// the exit status: 0, or 130 when stopped by a signal.
int RunNode(cli::FireServerCommandLine& c);

}  // namespace firefleet::fire_server
