// firefleet launch: the same episode as `sim`, run as separate OS processes over DDS: one
// fire_server, one base_station and one uav_agent per UAV, started by fork/exec and stopped by
// PID. Waits for the episode(s), prints the outcome and writes the CONTRACT JSON (the `sim`
// fields plus processes, wall_s, tau_per_s). It supervises the children (runtime/process): a
// child that fails is respawned, left out or ends the run by its role's --on-exit policy; on
// Ctrl-C or SIGTERM it stops every child it started and cleans the Fast DDS shared memory.
#include <signal.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "runtime/cli/node_command_lines.h"
#include "runtime/core/check.h"
#include "runtime/core/data_paths.h"
#include "runtime/core/checkpoint.h"
#include "runtime/core/learning/policy_factory.h"
#include "runtime/events/event_log.h"
#include "runtime/process/supervisor.h"
#include "runtime/core/robots/arena.h"
#include "runtime/dds/convert.h"
#include "runtime/dds/dds_options.h"
#include "runtime/dds/security.h"
#include "tools/commands.h"
#include "tools/world_options.h"

namespace firefleet::tools {

namespace {

namespace fs = std::filesystem;

// From this many agents `--discovery auto` uses a Discovery Server (docs/perf.md, "Discovery").
constexpr int kDiscoveryServerFrom = 30;

struct LaunchOptions {
  dds::ParticipantOptions dds;
  int episodes = 1;
  int tau_period_ms = 0;
  int beacon_wait_ms = 0;     // 0 = scaled with the number of agents
  int command_timeout_ms = 0;  // 0 = derived from the beacon wait
  int join_timeout_ms = 120000;
  int wait_viewers = 0;
  int stock = -1;
  std::string bin_dir;
  std::string log_dir;
  std::string discovery = "auto";  // simple | server | auto
  bool discovery_server = false;     // --discovery-server: the same as --discovery server
  int discovery_port = 0;            // 0 = 11811 + domain id
  bool quiet = false;
  std::string radio = "fused";
  std::vector<std::string> on_exit;  // ROLE=POLICY
  bool checkpoint = true;
  // Robots (docs/robots.md): an arena and a vehicle make the run tracked.
  std::string arena;
  std::string vehicle;        // "" = unicycle with an arena, lattice without
  double time_scale = 1.0;
  double arrival_timeout_s = -1.0;
  double pose_noise = 0.0;
  double heading_noise = 0.0;
  double actuation_noise = 0.0;
};

std::string SelfDir() {
  const std::string dir = core::ExecutableDir();
  FIREFLEET_THROW_UNLESS(!dir.empty(), "cannot find the firefleet executable's directory");
  return dir;
}

sigset_t LaunchSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGCHLD);
  return set;
}

nlohmann::json ExitJson(const process::ExitRecord& r) {
  return {{"role", r.role},
          {"id", r.id < 0 ? nlohmann::json(nullptr) : nlohmann::json(r.id)},
          {"pid", r.pid},
          {"status", r.status},
          {"signal", r.signal == 0 ? nlohmann::json(nullptr) : nlohmann::json(r.signal)},
          {"code", r.code < 0 ? nlohmann::json(nullptr) : nlohmann::json(r.code)},
          {"wall_s", r.wall_s},
          {"action", r.action}};
}

// The step of the world checkpoint (-1 when there is none or it cannot be read).
long long CheckpointTau(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return -1;
  try {
    return core::LoadCheckpointFile(path).tau;
  } catch (const std::exception&) {
    return -1;
  }
}

// {"fire_server": kB, "base_station": kB, "uav_agent_max": kB, "uav_agent_mean": kB}.
nlohmann::json MemoryJson(const process::Supervisor& fleet) {
  nlohmann::json j;
  long agent_max = 0;
  double agent_sum = 0;
  int agents = 0;
  for (int i = 0; i < fleet.size(); ++i) {
    if (fleet.spec(i).role == "uav_agent") {
      agent_max = std::max(agent_max, fleet.max_rss_kb(i));
      agent_sum += fleet.max_rss_kb(i);
      ++agents;
    } else {
      j[fleet.spec(i).role] = fleet.max_rss_kb(i);
    }
  }
  j["uav_agent_max"] = agent_max;
  j["uav_agent_mean"] = agents > 0 ? agent_sum / agents : 0.0;
  return j;
}

// The line of a child's log that says why it failed: its first "error" line, else its last line
// ("" when the log is empty or missing).
std::string FailureLine(const std::string& log) {
  std::ifstream in(log);
  std::string line;
  std::string last;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (line.find("error") != std::string::npos) return line;
    last = line;
  }
  return last;
}

}  // namespace

// Reads every file the children would read -- the policy's model, the arena, the DDS profile,
// the security directory (config and starts files were read by the option parser) -- so that a
// bad one gets `sim`'s one-line error before anything is spawned.
void CheckFleetFiles(const CommonOptions& o, const dds::ParticipantOptions& dds,
                     const std::string& arena) {
  if (o.world.agents > 0) core::MakePolicy(o.policy, o.model);
  if (!arena.empty()) core::robots::LoadArenaFile(arena);
  dds::ParticipantOptions checked = dds;
  // --secure without a folder: launch makes the identities itself (in its log folder) below.
  if (checked.secure && dds::SecurityDirFromFlagOrEnv(checked.security_dir).empty()) {
    checked.secure = false;
  }
  dds::CheckParticipantFiles(checked);
}

int RunLaunch(int argc, char** argv) {
  CommonOptions o;
  LaunchOptions l;
  po::options_description desc("launch options");
  AddWorldOptions(desc, o);
  dds::AddDdsOptions(desc, l.dds, /*with_discovery_server=*/false);
  const std::string discovery_help =
      "simple: every participant finds the others itself (SIMPLE discovery of the profile); "
      "server: launch starts a Fast DDS Discovery Server on 127.0.0.1 and every child is its "
      "client; auto: server from " + std::to_string(kDiscoveryServerFrom) + " agents on "
      "(docs/perf.md)";
  // clang-format off
  desc.add_options()
      ("episodes", po::value(&l.episodes)->default_value(1), "episodes; episode i uses seed + i")
      ("tau-period", po::value(&l.tau_period_ms)->default_value(0),
       "paced mode: one agent step every MS milliseconds (0 = lock-step)")
      ("radio", po::value(&l.radio)->default_value("fused"),
       "fused: fire_server simulates the radio channel from the positions it knows and sends "
       "each agent its image and the step's frame in one sample; agents send no beacon (one "
       "message each way per agent and step); relay: agents send beacons, fire_server "
       "broadcasts one frame of them per step (C deliveries); direct: every agent hears every "
       "other (C x C deliveries; for radio-fault studies)")
      ("beacon-wait", po::value(&l.beacon_wait_ms)->default_value(0),
       "agents' longest wait (ms) for beacons per step (0 = 650 relayed; 650 + 12 per agent "
       "direct; both + 10 per agent over 50)")
      ("command-timeout", po::value(&l.command_timeout_ms)->default_value(0),
       "server's longest wait (ms) for a step's commands (0 = derived from --beacon-wait)")
      ("join-timeout", po::value(&l.join_timeout_ms)->default_value(120000),
       "longest wait (ms) for discovery before the first step")
      ("wait-for-viewers", po::value(&l.wait_viewers)->default_value(0),
       "also wait (within --join-timeout) for N viewers started beside the run (firefleet "
       "record, monitor) to match fire_server before the first step, so that they see all of it")
      ("stock", po::value(&l.stock)->default_value(-1), "refills the station can grant (-1 = unlimited)")
      ("bin-dir", po::value(&l.bin_dir), "where fire_server, uav_agent, base_station are "
       "(default: next to firefleet)")
      ("logs", po::value(&l.log_dir), "directory for the children's logs (default: a temp dir)")
      ("discovery", po::value(&l.discovery)->default_value("auto"),
       discovery_help.c_str())
      ("discovery-server", po::bool_switch(&l.discovery_server), "the same as --discovery server")
      ("discovery-port", po::value(&l.discovery_port)->default_value(0),
       "UDP port of that server on 127.0.0.1 (0 = 11811 + the domain id, so that runs on other "
       "domains do not share it)")
      ("quiet", po::bool_switch(&l.quiet), "no progress lines")
      ("on-exit", po::value(&l.on_exit)->composing(),
       "ROLE=respawn|continue|stop, what to do when a child fails (ROLE: agent, station, server; "
       "repeatable). Defaults: agent=respawn, station=respawn, server=respawn (it resumes from "
       "its checkpoint; stop with --no-checkpoint)")
      ("no-checkpoint", "fire_server keeps no world checkpoint (then it cannot be respawned)")
      ("arena", po::value(&l.arena), "arena file (deploy/arenas/robotarium.ini): the agents drive "
       "simulated robots on it and fire_server tracks their poses (--poses tracked); starts "
       "default to uniform")
      ("vehicle", po::value(&l.vehicle), "lattice | unicycle (default: unicycle with --arena)")
      ("time-scale", po::value(&l.time_scale)->default_value(1.0),
       "simulated robots run K times faster than real time (1 = real time, 0 = unpaced)")
      ("arrival-timeout", po::value(&l.arrival_timeout_s)->default_value(-1.0),
       "longest simulated time (s) a step waits for the robots (-1 = the arena file's)")
      ("pose-noise", po::value(&l.pose_noise)->default_value(0.0),
       "simulated tracker noise on x and y (m, standard deviation)")
      ("heading-noise", po::value(&l.heading_noise)->default_value(0.0),
       "simulated tracker noise on the heading (rad)")
      ("actuation-noise", po::value(&l.actuation_noise)->default_value(0.0),
       "simulated actuation noise on v (m/s; 10x as rad/s on omega)");
  // clang-format on
  po::variables_map vm;
  if (!ParseCommandLine(argc, argv, desc,
                        "usage: firefleet launch [options]\n"
                        "Runs the episode of `firefleet sim` as separate processes over DDS:\n"
                        "fire_server, base_station and one uav_agent per UAV.",
                        vm)) {
    return 0;
  }
  if (!l.arena.empty() && vm["starts"].defaulted()) o.starts = "uniform";
  FinishWorldOptions(o);
  FIREFLEET_THROW_UNLESS(o.policy != "madqn" || o.world.agents > 0, "madqn needs agents");
  if (l.vehicle.empty()) l.vehicle = l.arena.empty() ? "lattice" : "unicycle";
  FIREFLEET_THROW_UNLESS(l.vehicle == "lattice" || l.vehicle == "unicycle", "unknown --vehicle '",
                         l.vehicle, "' (expected lattice or unicycle)");
  FIREFLEET_THROW_UNLESS(l.vehicle == "lattice" || !l.arena.empty(), "--vehicle ", l.vehicle,
                         " needs --arena FILE");
  const bool tracked = l.vehicle != "lattice";
  if (tracked) {
    l.arena = fs::absolute(l.arena).string();
    // Fails here, with the field named, rather than in every child.
    core::robots::Arena arena = core::robots::LoadArenaFile(l.arena);
    arena.Validate(o.world.forest.height);
    FIREFLEET_THROW_UNLESS(l.time_scale >= 0.0, "--time-scale must be >= 0, got ", l.time_scale);
  }
  FIREFLEET_THROW_UNLESS(l.episodes >= 1, "--episodes must be >= 1, got ", l.episodes);
  FIREFLEET_THROW_UNLESS(l.tau_period_ms >= 0, "--tau-period must be >= 0, got ", l.tau_period_ms);
  FIREFLEET_THROW_UNLESS(l.beacon_wait_ms >= 0 && l.command_timeout_ms >= 0,
                         "timeouts must be >= 0");
  l.checkpoint = vm.count("no-checkpoint") == 0;
  process::ExitPolicy agent_policy = process::ExitPolicy::kRespawn;
  process::ExitPolicy station_policy = process::ExitPolicy::kRespawn;
  process::ExitPolicy server_policy =
      l.checkpoint ? process::ExitPolicy::kRespawn : process::ExitPolicy::kStop;
  for (const std::string& rule : l.on_exit) {
    const std::size_t eq = rule.find('=');
    FIREFLEET_THROW_UNLESS(eq != std::string::npos, "--on-exit expects ROLE=POLICY, got '", rule,
                           "'");
    const std::string role = rule.substr(0, eq);
    const process::ExitPolicy policy = process::ParseExitPolicy(rule.substr(eq + 1));
    if (role == "agent" || role == "uav_agent") {
      agent_policy = policy;
    } else if (role == "station" || role == "base_station") {
      station_policy = policy;
    } else if (role == "server" || role == "fire_server") {
      FIREFLEET_THROW_UNLESS(policy != process::ExitPolicy::kRespawn || l.checkpoint,
                             "--on-exit server=respawn needs the checkpoint (drop --no-checkpoint)");
      FIREFLEET_THROW_UNLESS(policy != process::ExitPolicy::kContinue,
                             "--on-exit server=continue: the run cannot continue without its world");
      server_policy = policy;
    } else {
      throw Error("--on-exit: unknown role '" + role + "' (expected agent, station or server)");
    }
  }
  const int agents = o.world.agents;
  if (l.discovery_server) l.discovery = "server";
  FIREFLEET_THROW_UNLESS(l.discovery == "simple" || l.discovery == "server" || l.discovery == "auto",
                         "--discovery must be simple, server or auto, got '", l.discovery, "'");
  const bool use_server =
      l.discovery == "server" || (l.discovery == "auto" && agents >= kDiscoveryServerFrom);
  FIREFLEET_THROW_UNLESS(l.wait_viewers >= 0 && l.wait_viewers <= 1000,
                         "--wait-for-viewers must be in [0, 1000], got ", l.wait_viewers);
  FIREFLEET_THROW_UNLESS(l.discovery_port >= 0 && l.discovery_port <= 65535,
                         "--discovery-port must be in [0, 65535], got ", l.discovery_port);
  const int discovery_port = l.discovery_port > 0 ? l.discovery_port : 11811 + l.dds.domain_id;
  const bool relay = dds::ParseRadio(l.radio) != dds::Radio::kDirect;  // relay or fused
  // Beacon re-broadcasts recover lost beacons (and, relayed, lost frames). Direct, with C agents
  // every re-broadcast costs C deliveries, so they get rarer as the fleet grows (C = 10: 90 ms,
  // 50: 250 ms, 100: 450 ms); relayed, one costs one delivery.
  const int resend = relay ? 50 : 50 + 4 * agents;
  // Beyond 50 agents every step waits longer for the slowest of them (2 cores: a 200-agent step
  // took up to seconds, and with 650 ms 58 commands came after the server had given up on them,
  // so the run left `sim`): 10 ms more per agent over 50.
  const int beacon_wait = l.beacon_wait_ms > 0 ? l.beacon_wait_ms
                                               : 500 + 3 * resend + 10 * std::max(0, agents - 50);
  const int refill_wait = 500;
  const int command_timeout =
      l.command_timeout_ms > 0 ? l.command_timeout_ms : 2 * (beacon_wait + refill_wait) + 1000;
  const int agent_timeout = command_timeout + 1000;
  const int peer_timeout = 4 * beacon_wait;

  CheckFleetFiles(o, l.dds, l.arena);
  const std::string bin = l.bin_dir.empty() ? SelfDir() : l.bin_dir;
  for (const char* exe : {"fire_server", "uav_agent", "base_station"}) {
    FIREFLEET_THROW_UNLESS(access((bin + "/" + exe).c_str(), X_OK) == 0, "no executable ", bin,
                           "/", exe, " (build it, or pass --bin-dir)");
  }
  std::string work = l.log_dir;
  if (work.empty()) {
    char tmpl[] = "/tmp/firefleet-launch-XXXXXX";
    FIREFLEET_THROW_UNLESS(mkdtemp(tmpl) != nullptr, "cannot create a temp dir");
    work = tmpl;
  } else {
    fs::create_directories(work);
  }
  const std::string server_json = work + "/fire_server.json";
  std::remove(server_json.c_str());
  const std::string checkpoint = work + "/fire_server.ckpt";
  std::remove(checkpoint.c_str());
  // Each node appends its structured events (runtime/events) to <node>.events.jsonl.
  for (const auto& entry : fs::directory_iterator(work)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 13 && name.substr(name.size() - 13) == ".events.jsonl") {
      fs::remove(entry.path());
    }
  }
  const auto events_file = [&](const std::string& node) {
    return work + "/" + node + ".events.jsonl";
  };

  // Signals are handled synchronously below (sigtimedwait); children get a clean mask.
  const sigset_t signals = LaunchSignals();
  sigset_t old_mask;
  sigprocmask(SIG_BLOCK, &signals, &old_mask);

  // Every child gets launch's DDS options (domain, profile, faults, security, discovery).
  dds::ParticipantOptions child_dds = l.dds;
  if (use_server) child_dds.discovery_server = "127.0.0.1:" + std::to_string(discovery_port);
  // DDS Security: every child gets --security-dir (its identity follows from its role).
  std::string security_dir = dds::SecurityDirFromFlagOrEnv(l.dds.security_dir);
  if (l.dds.secure || !security_dir.empty()) {
    if (security_dir.empty()) security_dir = work + "/security";
    security_dir = fs::absolute(security_dir).string();
    std::vector<std::string> identities = {"fire_server", "base_station", "observer"};
    for (int k = 0; k < agents; ++k) identities.push_back("agent_" + std::to_string(k));
    bool complete = true;
    for (const std::string& id : identities) {
      complete = complete && dds::MissingSecurityFiles(security_dir, id).empty();
    }
    if (!complete) {
      const std::string log = work + "/make-security.log";
      process::ChildProcess make({"/bin/bash", dds::MakeSecurityScript(), security_dir,
                                  std::to_string(agents)},
                                 {.log = log});
      make.Wait(600000);
      FIREFLEET_THROW_UNLESS(make.ExitedOk(),
                             "cannot make the DDS security identities in ", security_dir, " (see ",
                             log, ")");
    }
    child_dds.security_dir = security_dir;
  }

  const double start = NowSeconds();
  int exit_code = 0;
  bool completed = false;
  nlohmann::json memory;
  nlohmann::json exits = nlohmann::json::array();
  nlohmann::json respawns = nlohmann::json::array();
  {
    process::Supervisor fleet;
    if (use_server) {
      if (!l.quiet) {
        std::fprintf(stderr, "launch: %d agents: discovery through a Discovery Server on %s "
                     "(tools: --discovery-server %s)\n", agents,
                     child_dds.discovery_server.c_str(), child_dds.discovery_server.c_str());
      }
      // The server binary itself, not the `fastdds discovery` Python wrapper: stopping the
      // wrapper by its pid left its fast-discovery-server child running after every launch.
      fleet.Start({"discovery_server", -1,
                   {"/usr/bin/env", "fast-discovery-server", "-i", "0", "-l", "127.0.0.1", "-p",
                    std::to_string(discovery_port)},
                   {.log = work + "/discovery_server.log"},
                   process::ExitPolicy::kRespawn});
      usleep(500000);
    }
    cli::BaseStationCommandLine station = cli::StationCommandLine(o);
    station.capacity = o.world.capacity > 0 ? o.world.capacity : 1;
    station.stock = l.stock;
    station.dds = child_dds;
    station.events = events_file("base_station");
    fleet.Start({"base_station", -1, cli::Argv(bin + "/base_station", station),
                 {.log = work + "/base_station.log"},
                 station_policy});
    for (int k = 0; k < agents; ++k) {
      cli::UavAgentCommandLine a = cli::AgentCommandLine(o, k);
      a.radio = l.radio;
      a.beacon_wait_ms = beacon_wait;
      a.resend_ms = resend;
      a.peer_timeout_ms = peer_timeout;
      a.refill_wait_ms = refill_wait;
      a.paced = l.tau_period_ms > 0;
      a.join_timeout_ms = l.join_timeout_ms;
      a.vehicle = l.vehicle;
      if (tracked) a.arena = l.arena;
      a.time_scale = l.time_scale;
      a.pose_noise = l.pose_noise;
      a.heading_noise = l.heading_noise;
      a.actuation_noise = l.actuation_noise;
      a.noise_seed = static_cast<std::uint64_t>(o.seed);
      a.dds = child_dds;
      a.events = events_file("uav_agent_" + std::to_string(k));
      fleet.Start({"uav_agent", k, cli::Argv(bin + "/uav_agent", a),
                   {.log = work + "/uav_agent_" + std::to_string(k) + ".log"}, agent_policy});
    }
    cli::FireServerCommandLine s;
    s.world = o;
    s.world.json = server_json;
    s.dds = child_dds;
    s.episodes = l.episodes;
    s.tau_period_ms = l.tau_period_ms;
    s.radio = l.radio;
    // Almost the agents' own wait: under loss a beacon can be late because its agent's image
    // needed a repair.
    s.radio_wait_ms = std::max(0, beacon_wait - 150);
    s.command_timeout_ms = command_timeout;
    s.agent_timeout_ms = agent_timeout;
    s.join_timeout_ms = l.join_timeout_ms;
    s.wait_viewers = l.wait_viewers;
    s.progress = !l.quiet;
    if (tracked) {
      s.poses = "tracked";
      s.arena = l.arena;
      s.arrival_timeout_s = l.arrival_timeout_s;
    }
    if (l.checkpoint) s.checkpoint = checkpoint;
    s.events = events_file("fire_server");
    const int server_index =
        fleet.Start({"fire_server", -1, cli::Argv(bin + "/fire_server", s), {}, server_policy});
    if (!l.quiet) {
      std::fprintf(stderr,
                   "launch: started %d processes (fire_server, base_station, %d uav_agent) on DDS "
                   "domain %d; logs in %s\n",
                   fleet.size(), agents, l.dds.domain_id, work.c_str());
    }

    // Supervise: the server's exit ends the run. A child that fails is respawned, left out or
    // ends the run, by its role's --on-exit policy; a signal stops everything.
    bool interrupted = false;
    bool stopped = false;
    int agents_given_up = 0;
    std::string first_failure;  // the first failed child's error line, and its log
    double last_sample = 0.0;
    std::size_t exits_seen = 0;
    while (true) {
      if (NowSeconds() - last_sample >= 1.0) {
        fleet.SampleMemory();
        last_sample = NowSeconds();
      }
      const timespec slice{0, 100'000'000};
      const int sig = sigtimedwait(&signals, nullptr, &slice);
      if (sig == SIGINT || sig == SIGTERM) {
        interrupted = true;
        break;
      }
      stopped = fleet.Poll();
      for (; exits_seen < fleet.exits().size(); ++exits_seen) {
        // Where the world was: the step of its last checkpoint (a model update).
        nlohmann::json e = ExitJson(fleet.exits()[exits_seen]);
        e["tau_checkpoint"] = CheckpointTau(checkpoint);
        exits.push_back(e);
        const process::ExitRecord& r = fleet.exits()[exits_seen];
        const int child = fleet.Find(r.role, r.id);
        const std::string log = child >= 0 ? fleet.spec(child).spawn.log : "";
        if (first_failure.empty() && !log.empty()) {
          first_failure = r.role + (r.id >= 0 ? " " + std::to_string(r.id) : "") + ": '" +
                          FailureLine(log) + "'";
        }
        if (r.role == "uav_agent" && r.action == "give_up") ++agents_given_up;
      }
      // Every agent failed at start and was given up: the fleet cannot step.
      if (agents > 0 && agents_given_up == agents) {
        std::fprintf(stderr, "launch: error: every uav_agent failed and was given up; first %s "
                     "(logs in %s)\n", first_failure.c_str(), work.c_str());
        stopped = true;
        break;
      }
      if (stopped || !fleet.Alive(server_index)) break;
    }
    completed = !interrupted && !stopped && fleet.process(server_index).ExitedOk();
    if (interrupted) {
      std::fprintf(stderr, "launch: interrupted; stopping %d processes\n", fleet.RunningCount());
      fleet.StopAll(3000);
      exit_code = 130;
    } else if (!completed) {
      if (agents_given_up < agents || agents == 0) {
        std::fprintf(stderr,
                     "launch: error: the run ended before fire_server finished%s%s (logs in %s)\n",
                     first_failure.empty() ? "" : "; first failure: ", first_failure.c_str(),
                     work.c_str());
      }
      fleet.StopAll(3000);
      exit_code = 1;
    } else {
      // The server finished: agents and station exit on the last result; then stop leftovers.
      fleet.WaitAll(5000);
      fleet.StopAll(2000);
    }
    for (const process::RespawnRecord& r : fleet.respawns()) {
      respawns.push_back({{"role", r.role}, {"id", r.id < 0 ? nlohmann::json(nullptr) : nlohmann::json(r.id)},
                          {"pid", r.pid}, {"wall_s", r.wall_s}, {"attempt", r.attempt}});
    }
    // Agents that finished leave their shared-memory segments behind on purpose (see
    // uav_agent/main.cc); so do processes that died.
    process::CleanSharedMemory();
    memory = MemoryJson(fleet);
  }
  sigprocmask(SIG_SETMASK, &old_mask, nullptr);
  const double wall = NowSeconds() - start;
  if (exit_code != 0) {
    // Still a JSON document: what happened, without an episode result.
    nlohmann::json all_deviations = nlohmann::json::object();
    for (const auto& [episode, counts] : events::DeviationsByEpisode(events::ReadEventsInDir(work))) {
      events::AddDeviations(counts, &all_deviations);
    }
    WriteJson({{"completed", false}, {"exact", false}, {"deviations", all_deviations},
               {"exits", exits}, {"respawns", respawns}, {"wall_s", wall},
               {"events", events::EventCounts(events::ReadEventsInDir(work))},
               {"config", WorldToJson(o)}, {"logs", work}},
              o.json);
    return exit_code;
  }

  std::ifstream in(server_json);
  FIREFLEET_THROW_UNLESS(in.good(), "fire_server wrote no result (", server_json, ")");
  const nlohmann::json server = nlohmann::json::parse(in);
  const nlohmann::json& list = server.at("episodes");
  // A respawned server reports the episodes it finished itself (from the one it resumed).
  FIREFLEET_THROW_UNLESS(!list.empty(), "fire_server finished no episode (", server_json, ")");
  FIREFLEET_THROW_UNLESS(static_cast<int>(list.size()) == l.episodes || !respawns.empty(),
                         "fire_server finished ", list.size(), " of ", l.episodes, " episodes");
  // Every node's deviations (fallbacks that can change the episode), from their events: an
  // episode is exact, and must equal `sim`, only without any.
  const std::vector<nlohmann::json> node_events = events::ReadEventsInDir(work);
  const std::map<std::uint32_t, nlohmann::json> deviations =
      events::DeviationsByEpisode(node_events);
  nlohmann::json all_deviations = nlohmann::json::object();
  for (const auto& [episode, counts] : deviations) events::AddDeviations(counts, &all_deviations);
  nlohmann::json episodes = list;
  for (nlohmann::json& e : episodes) {
    const auto episode = static_cast<std::uint32_t>(e.at("seed").get<long long>() - o.seed);
    const auto it = deviations.find(episode);
    e["deviations"] = it != deviations.end() ? it->second : nlohmann::json::object();
    e["exact"] = e["deviations"].empty();
  }
  double stepping_s = 0.0;
  long long steps = 0;
  double sum_f = 0.0;
  for (const nlohmann::json& e : list) {
    stepping_s += e.at("wall_s").get<double>();
    steps += e.at("tau_final").get<long long>();
    sum_f += e.at("f").get<double>();
  }
  nlohmann::json j = episodes.at(0);
  j["deviations"] = all_deviations;
  j["exact"] = all_deviations.empty();
  const double f = j.at("f").get<double>();
  const char* outcome = f > 0.8 ? "win" : (f > 0.2 ? "limited" : "loss");
  j["outcome"] = outcome;
  j["processes"] = agents + 2 + (use_server ? 1 : 0);
  j["discovery"] = use_server ? "server" : "simple";
  j["wall_s"] = wall;
  j["tau_per_s"] = stepping_s > 0 ? steps / stepping_s : 0.0;
  j["agent_steps_per_s"] = stepping_s > 0 ? steps * agents / stepping_s : 0.0;
  j["rejects"] = server.at("rejects");
  j["discovery_s"] = list.at(0).at("discovery_s");
  j["rss_kb"] = memory;
  j["secure"] = !security_dir.empty();
  j["config"] = WorldToJson(o);
  j["completed"] = completed;
  j["exits"] = exits;
  j["respawns"] = respawns;
  // What the nodes reported (given_up, taken_back, rejoined, resumed, replayed, refilled, ...),
  // and what each refused, by reason (each node's last "rejects" record).
  j["events"] = events::EventCounts(node_events);
  nlohmann::json node_rejects = nlohmann::json::object();
  for (const nlohmann::json& e : node_events) {
    if (e.value("event", "") == "rejects") node_rejects[e.value("node", "?")] = e.value("by_reason", "");
  }
  j["node_rejects"] = node_rejects;
  j["vehicle"] = l.vehicle;
  if (tracked) {
    j["arena"] = l.arena;
    j["time_scale"] = l.time_scale;
  }
  if (l.episodes > 1) {
    j["episodes"] = episodes;
    j["mean_f"] = sum_f / l.episodes;
  }
  std::printf("seed: %lld\nagents: %d\npolicy: %s\nprocesses: %d\nf: %.4f\noutcome: %s\n"
              "healthy: %d\non_fire: %d\nburnt: %d\nt_final: %d\ntau_final: %lld\n"
              "forest_digest: %s\nwall_s: %.2f\ntau_per_s: %.1f\n",
              o.seed, agents, o.policy.c_str(), agents + 2, f, outcome,
              j.at("healthy").get<int>(), j.at("on_fire").get<int>(), j.at("burnt").get<int>(),
              j.at("t_final").get<int>(), j.at("tau_final").get<long long>(),
              j.at("forest_digest").get<std::string>().c_str(), wall,
              j.at("tau_per_s").get<double>());
  if (l.episodes > 1) std::printf("episodes: %d\nmean_f: %.4f\n", l.episodes, sum_f / l.episodes);
  std::printf("exact: %s\n", all_deviations.empty() ? "true" : "false");
  if (!all_deviations.empty()) std::printf("deviations: %s\n", all_deviations.dump().c_str());
  if (tracked && j.contains("sim_time_s")) {
    double driven = 0.0;
    for (const auto& d : j.at("distance_m")) driven += d.get<double>();
    std::printf("sim_time_s: %.1f\ndistance_m: %.2f (all robots)\nmin_separation_m: %s\n"
                "collisions: %lld\nboundary_violations: %lld\nactuator_violations: %lld\n"
                "arrival_timeouts: %lld\n",
                j.at("sim_time_s").get<double>(), driven, j.at("min_separation_m").dump().c_str(),
                j.at("collisions").get<long long>(), j.at("boundary_violations").get<long long>(),
                j.at("actuator_violations").get<long long>(),
                j.at("arrival_timeouts").get<long long>());
  }
  if (!exits.empty()) {
    std::printf("exits: %zu (respawns: %zu)\n", exits.size(), respawns.size());
  }
  WriteJson(j, o.json);
  return 0;
}

}  // namespace firefleet::tools
