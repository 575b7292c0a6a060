// base_station: the refill service (see base_station.h).
#include <cstdio>

#include "base_station/base_station.h"
#include "runtime/dds/dds_options.h"
#include "runtime/dds/stop_signal.h"
#include "tools/world_options.h"

namespace {

namespace po = boost::program_options;
using firefleet::base_station::BaseStation;
using firefleet::base_station::BaseStationOptions;

int Main(int argc, char** argv) {
  BaseStationOptions o;
  po::options_description desc("base_station options");
  // clang-format off
  desc.add_options()
      ("station-x", po::value(&o.position.x)->default_value(5), "station x (agent frame)")
      ("station-y", po::value(&o.position.y)->default_value(5), "station y (agent frame)")
      ("capacity", po::value(&o.capacity)->default_value(10), "retardant units per refill")
      ("stock", po::value(&o.stock)->default_value(-1), "refills it can grant (-1 = unlimited)")
      ("idle-timeout", po::value(&o.idle_timeout_ms)->default_value(0),
       "exit after this long (ms) without a request (0 = never)");
  // clang-format on
  firefleet::dds::AddDdsOptions(desc, o.dds);
  po::variables_map vm;
  if (!firefleet::tools::ParseCommandLine(
          argc, argv, desc,
          "usage: base_station [options]\n"
          "Grants refills to uav_agent processes that reach the station with an empty tank.",
          vm)) {
    return 0;
  }
  firefleet::dds::StopSignal stop;  // before any DDS thread exists
  BaseStation station(o);
  const auto stats = station.Run(stop.flag());
  std::fprintf(stderr, "base_station: %u granted, %u refused, %u repeated; rejected: %s\n",
               stats.granted, stats.refused, stats.repeated, station.RejectSummary().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return firefleet::dds::RunMain("base_station", Main, argc, argv);
}
