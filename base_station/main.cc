// base_station: the refill service (see base_station.h).
#include <cstdio>

#include "base_station/base_station.h"
#include "runtime/cli/log.h"
#include "runtime/cli/node_command_lines.h"
#include "runtime/dds/dds_options.h"
#include "runtime/dds/stop_signal.h"
#include "runtime/events/event_log.h"

namespace {

namespace po = boost::program_options;
namespace cli = firefleet::cli;
using firefleet::base_station::BaseStation;
using firefleet::base_station::BaseStationOptions;

int Main(int argc, char** argv) {
  firefleet::cli::BaseStationCommandLine c;
  po::options_description desc("base_station options");
  firefleet::cli::AddOptions(desc, c);
  po::variables_map vm;
  if (!firefleet::cli::ParseCommandLine(
          argc, argv, desc,
          "usage: base_station [options]\n"
          "Grants refills to uav_agent processes that reach the station with an empty tank.",
          vm)) {
    return 0;
  }
  cli::SetLogLevel(cli::ParseLogLevel(c.log_level));
  BaseStationOptions o;
  o.position = {c.world.station_x, c.world.station_y};
  o.capacity = c.capacity;
  o.stock = c.stock;
  o.idle_timeout_ms = c.idle_timeout_ms;
  o.events = c.events;
  o.dds = c.dds;
  firefleet::dds::StopSignal stop;  // before any DDS thread exists
  BaseStation station(o);
  const auto stats = station.Run(stop.flag());
  firefleet::events::EventLog(o.events, "base_station")
      .Emit("rejects", {{"total", stats.rejected}, {"by_reason", station.RejectSummary()}});
  cli::Log(cli::LogLevel::kInfo, "base_station: %u granted, %u refused, %u repeated; rejected: %s\n",
               stats.granted, stats.refused, stats.repeated, station.RejectSummary().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return firefleet::dds::RunMain("base_station", Main, argc, argv);
}
