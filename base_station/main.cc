// base_station: the refill service (see base_station.h and node.h).
#include "base_station/node.h"
#include "runtime/dds/dds_options.h"

namespace {

int Main(int argc, char** argv) {
  firefleet::cli::BaseStationCommandLine c;
  if (!firefleet::cli::ParseNode(argc, argv, "base_station",
                                 "usage: base_station [options]\n"
                                 "Grants refills to uav_agent processes that reach the station "
                                 "with an empty tank.",
                                 c)) {
    return 0;
  }
  return firefleet::base_station::RunNode(c);
}

}  // namespace

int main(int argc, char** argv) {
  return firefleet::dds::RunMain("base_station", Main, argc, argv);
}
