// The command line of each node process, defined once. A node's main binds its option table to
// one of these structs (AddOptions) and turns the struct into its options struct; whoever
// starts a node (firefleet launch, campaign, the multi-process tests) fills the struct and runs
// `{binary} + ToArgs(x)`. Parse(ToArgs(x)) == x for every field (tests/cli).
//
// The structs hold the options as typed on the command line (strings for enums, file names
// unread); checking them and loading files is the node's job after parsing.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <boost/program_options.hpp>

#include "runtime/cli/world_options.h"
#include "runtime/dds/participant.h"

namespace firefleet::cli {

// fire_server: the world options, the DDS options and the server's own.
struct FireServerCommandLine {
  CommonOptions world;
  dds::ParticipantOptions dds;
  int episodes = 1;                 // episode i uses seed + i
  std::string radio = "fused";      // fused | relay | direct
  int radio_wait_ms = 400;          // relay: longest wait for a step's beacons
  int tau_period_ms = 0;            // paced: one agent step every this many ms (0 = lock-step)
  int command_timeout_ms = 2000;    // lock-step: longest wait for a step's commands
  int agent_timeout_ms = 3000;      // an agent silent this long is no longer waited for
  int join_timeout_ms = 60000;      // longest wait for all agents before an episode
  std::string checkpoint;           // world checkpoint file ("" = none)
  bool progress = false;            // progress lines on stderr
  std::string poses = "lattice";    // lattice | tracked
  std::string arena;                // arena file ("" = none)
  double arrival_timeout_s = -1.0;  // tracked: simulated s a step waits (-1 = the arena's)
  std::string events;               // structured event records, JSON Lines ("" = none)
  std::string log_level = "info";   // --log-level: debug | info | warn | error
  int wait_viewers = 0;             // viewers (forest readers) to wait for before a first step

  bool operator==(const FireServerCommandLine& other) const;
};

// uav_agent: one UAV.
struct UavAgentCommandLine {
  int id = -1;  // required on the command line
  // The world as the agent needs it: the table's kAgent rows (agents, forest, policy, model,
  // capacity, refill, u-limit, station, bounds); the other fields keep their defaults.
  CommonOptions world;
  std::string radio = "fused";     // fused | relay | direct
  int beacon_wait_ms = 500;
  int peer_timeout_ms = 2000;
  int refill_wait_ms = 500;     // paced: longest wait for a grant before hovering a step
  int station_timeout_ms = 15000;  // lock-step: the station is gone after this long unheard
  bool paced = false;              // the world is paced (fire_server --tau-period > 0)
  int resend_ms = 50;
  int join_timeout_ms = 60000;
  int idle_timeout_ms = 0;  // 0 = never
  bool verbose = false;
  std::string vehicle = "lattice";  // lattice | unicycle
  std::string arena;                // arena file ("" = none)
  double time_scale = 1.0;  // simulated s per wall s (0 = unpaced)
  int pose_wait_ms = 20;
  double pose_noise = 0.0;       // m, standard deviation on x and y
  double heading_noise = 0.0;    // rad
  double actuation_noise = 0.0;  // m/s on v (core::robots::SetActuationNoise)
  std::uint64_t noise_seed = 0;  // robot K uses noise_seed + K
  std::string events;            // structured event records, JSON Lines ("" = none)
  std::string log_level = "info";  // --log-level: debug | info | warn | error
  dds::ParticipantOptions dds;

  bool operator==(const UavAgentCommandLine& other) const;
};

// base_station: the refill service.
struct BaseStationCommandLine {
  CommonOptions world;      // the table's kStation rows: where the station is (agent frame)
  int capacity = 10;        // retardant units per refill
  int stock = -1;           // refills it can grant (-1 = unlimited)
  int idle_timeout_ms = 0;  // 0 = never
  std::string events;       // structured event records, JSON Lines ("" = none)
  std::string log_level = "info";  // --log-level: debug | info | warn | error
  dds::ParticipantOptions dds;

  bool operator==(const BaseStationCommandLine& other) const;
};

// Agent `id`'s command line with the world fire_server runs (`world` after FinishWorldOptions);
// the rest keeps its defaults.
UavAgentCommandLine AgentCommandLine(const CommonOptions& world, int id);
// The station's command line at the world's station; the rest keeps its defaults.
BaseStationCommandLine StationCommandLine(const CommonOptions& world);

// The node's whole option table (its main's), bound to `out`; defaults are the struct's.
void AddOptions(po::options_description& desc, FireServerCommandLine& out);
void AddOptions(po::options_description& desc, UavAgentCommandLine& out);
void AddOptions(po::options_description& desc, BaseStationCommandLine& out);

// The command line that parses back to `x`, without argv[0]: every option written out (doubles
// exactly), except unset file names and false switches.
std::vector<std::string> ToArgs(const FireServerCommandLine& x);
std::vector<std::string> ToArgs(const UavAgentCommandLine& x);
std::vector<std::string> ToArgs(const BaseStationCommandLine& x);

// `args` (argv without argv[0]) parsed by the node's option table. Throws po::error for an
// unknown option, a bad value or a missing required one (uav_agent --id).
template <typename CommandLine>
CommandLine Parse(const std::vector<std::string>& args) {
  CommandLine x;
  po::options_description desc;
  AddOptions(desc, x);
  ParseArgs(args, desc);
  return x;
}

// A node main's parse: `argv` against the node's table (AddOptions) into `x`, with --help
// (`usage`, then "NAME options"), --version, --config and --dump-config (ParseCommandLine).
// Returns false when the caller exits 0 (one of those was handled).
template <typename CommandLine>
bool ParseNode(int argc, char** argv, const std::string& name, const std::string& usage,
               CommandLine& x) {
  po::options_description desc(name + " options");
  AddOptions(desc, x);
  po::variables_map vm;
  return ParseCommandLine(argc, argv, desc, usage, vm);
}

// `binary` followed by ToArgs(x): a whole argv for process::ChildProcess.
template <typename CommandLine>
std::vector<std::string> Argv(const std::string& binary, const CommandLine& x) {
  std::vector<std::string> argv = {binary};
  const std::vector<std::string> args = ToArgs(x);
  argv.insert(argv.end(), args.begin(), args.end());
  return argv;
}

}  // namespace firefleet::cli
