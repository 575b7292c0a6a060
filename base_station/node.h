// base_station as a process: its command line turned into BaseStationOptions, the run with a
// clean stop on SIGINT/SIGTERM and its summary. The main only parses (base_station/main.cc).
#pragma once

#include "base_station/base_station.h"
#include "runtime/cli/node_command_lines.h"

namespace firefleet::base_station {

// The options of a parsed command line.
BaseStationOptions OptionsOf(const cli::BaseStationCommandLine& c);

// Serves until the last result or a signal; logs the summary. Returns the exit status (0).
int RunNode(const cli::BaseStationCommandLine& c);

}  // namespace firefleet::base_station
