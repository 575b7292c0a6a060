#include "base_station/node.h"

#include "runtime/cli/log.h"
#include "runtime/dds/stop_signal.h"
#include "runtime/events/event_log.h"

namespace firefleet::base_station {

BaseStationOptions OptionsOf(const cli::BaseStationCommandLine& c) {
  BaseStationOptions o;
  o.position = {c.world.station_x, c.world.station_y};
  o.capacity = c.capacity;
  o.stock = c.stock;
  o.idle_timeout_ms = c.idle_timeout_ms;
  o.events = c.events;
  o.dds = c.dds;
  return o;
}

int RunNode(const cli::BaseStationCommandLine& c) {
  cli::SetLogLevel(cli::ParseLogLevel(c.log_level));
  const BaseStationOptions o = OptionsOf(c);
  dds::StopSignal stop;  // before any DDS thread exists
  BaseStation station(o);
  const BaseStationStats stats = station.Run(stop.flag());
  events::EventLog(o.events, "base_station")
      .Emit("rejects", {{"total", stats.rejected}, {"by_reason", station.RejectSummary()}});
  cli::Log(cli::LogLevel::kInfo, "base_station: %u granted, %u refused, %u repeated; rejected: %s\n",
           stats.granted, stats.refused, stats.repeated, station.RejectSummary().c_str());
  return 0;
}

}  // namespace firefleet::base_station
