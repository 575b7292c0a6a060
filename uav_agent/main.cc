// uav_agent: the onboard process of one UAV (see uav_agent.h and node.h).
#include "runtime/dds/dds_options.h"
#include "uav_agent/node.h"

namespace {

int Main(int argc, char** argv) {
  firefleet::cli::UavAgentCommandLine c;
  if (!firefleet::cli::ParseNode(argc, argv, "uav_agent",
                                 "usage: uav_agent --id K [options]\n"
                                 "One UAV: reads its camera image, the fire alert and the "
                                 "beacons, sends its commands\nto fire_server and asks "
                                 "base_station for refills.",
                                 c)) {
    return 0;
  }
  return firefleet::uav_agent::RunNode(c);
}

}  // namespace

int main(int argc, char** argv) { return firefleet::dds::RunMain("uav_agent", Main, argc, argv); }
