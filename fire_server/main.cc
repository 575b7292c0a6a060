// fire_server: the world process (see fire_server.h and node.h).
#include "fire_server/node.h"
#include "runtime/dds/dds_options.h"

namespace {

int Main(int argc, char** argv) {
  firefleet::cli::FireServerCommandLine c;
  if (!firefleet::cli::ParseNode(argc, argv, "fire_server",
                                 "usage: fire_server [options]\n"
                                 "The world: forest, clock and true poses; steps the episode "
                                 "with the uav_agent\nprocesses over DDS and writes the results "
                                 "(--json).",
                                 c)) {
    return 0;
  }
  return firefleet::fire_server::RunNode(c);
}

}  // namespace

int main(int argc, char** argv) { return firefleet::dds::RunMain("fire_server", Main, argc, argv); }
