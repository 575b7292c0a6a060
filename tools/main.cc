// firefleet: the command-line tool users touch.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include <boost/program_options.hpp>

#include "runtime/core/check.h"
#include "tools/commands.h"
#include "tools/world_options.h"

namespace {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(int argc, char** argv);
};

// Sub-commands, in the order --help lists them.
constexpr Command kCommands[] = {
    {"sim", "one episode in-process", firefleet::tools::RunSim},
    {"eval", "Monte Carlo evaluation over N in-process episodes", firefleet::tools::RunEval},
    {"table2", "the paper's Table II beside our numbers", firefleet::tools::RunTable2},
    {"launch", "the sim episode as separate processes over DDS", firefleet::tools::RunLaunch},
    {"campaign", "the fault matrix over several seeds (needs root)", firefleet::tools::RunCampaign},
    {"bench-dds", "lock-step steps/s over DDS beside a raw round trip", firefleet::tools::RunDdsBench},
    {"render", "draw an episode as PNG and animated GIF", firefleet::tools::RunRender},
    {"plot", "PNG charts of eval / table2 JSON (f distribution, Table II)", firefleet::tools::RunPlot},
    {"record", "record every firefleet topic into one MCAP (or SQLite) file", firefleet::tools::RunRecord},
    {"replay", "publish a recording back at 1x or faster", firefleet::tools::RunReplay},
    {"monitor", "live terminal view of a running deployment", firefleet::tools::RunMonitor},
    {"topic", "list the domain's topics, echo one as JSON lines, measure its rate",
     firefleet::tools::RunTopic},
    {"bridge", "serve every topic live to Foxglove (WebSocket)", firefleet::tools::RunBridge},
    {"train", "MADQN training (writes a model file)", firefleet::tools::RunTrain},
    {"robots-eval", "tracked episodes: step times, distance, separation", firefleet::tools::RunRobotsEval},
    {"occupancy", "how often agents share a cell or leave a window (in-process)",
     firefleet::tools::RunOccupancy},
    {"robotarium", "export the episode as a Robotarium experiment (main.py + data)",
     firefleet::tools::RunRobotarium},
};

void PrintUsage(std::FILE* out) {
  std::fprintf(out,
               "usage: firefleet <command> [options]   (firefleet <command> --help for more)\n\n"
               "commands:\n");
  for (const Command& c : kCommands) std::fprintf(out, "  %-11s %s\n", c.name, c.summary);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    PrintUsage(stderr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--version") {
    std::printf("%s\n", firefleet::cli::VersionText());
    return 0;
  }
  if (name == "--help" || name == "-h" || name == "help") {
    PrintUsage(stdout);
    return 0;
  }
  // `--json -`: stdout carries only the JSON document; every text line goes to stderr.
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json=-" || (a == "--json" && i + 1 < argc && std::strcmp(argv[i + 1], "-") == 0)) {
      firefleet::tools::ReserveStdoutForJson();
      break;
    }
  }
  for (const Command& c : kCommands) {
    if (name != c.name) continue;
    std::string prog = std::string("firefleet ") + c.name;
    argv[1] = prog.data();
    try {
      return c.run(argc - 1, argv + 1);
    } catch (const boost::program_options::error& e) {
      std::fprintf(stderr, "firefleet %s: error: %s\n", c.name, e.what());
      return 2;
    } catch (const firefleet::Error& e) {
      std::fprintf(stderr, "firefleet %s: error: %s\n", c.name, e.what());
      return 1;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "firefleet %s: error: %s\n", c.name, e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "firefleet: error: unknown command '%s'\n", name.c_str());
  PrintUsage(stderr);
  return 2;
}
