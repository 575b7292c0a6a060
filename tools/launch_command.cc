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

#include "runtime/cli/fleet_plan.h"
#include "runtime/cli/node_command_lines.h"
#include "runtime/cli/outcome.h"
#include "runtime/core/check.h"
#include "runtime/core/robots/vehicle.h"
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
#include "tools/launch_command.h"
#include "tools/world_options.h"

namespace firefleet::tools {

namespace {

namespace fs = std::filesystem;

// From this many agents `--discovery auto` uses a Discovery Server (docs/perf.md, "Discovery").
constexpr int kDiscoveryServerFrom = 30;

std::string SelfDir() {
  const std::string dir = core::ExecutableDir();
  FIREFLEET_THROW_UNLESS(!dir.empty(), "cannot find the firefleet executable's directory");
  return dir;
}

// SIGINT, SIGTERM and SIGCHLD blocked while it lives: launch handles them synchronously
// (sigtimedwait); its children get a clean mask (runtime/process).
class BlockedSignals {
 public:
  BlockedSignals() {
    sigemptyset(&signals_);
    sigaddset(&signals_, SIGINT);
    sigaddset(&signals_, SIGTERM);
    sigaddset(&signals_, SIGCHLD);
    sigprocmask(SIG_BLOCK, &signals_, &old_mask_);
  }
  ~BlockedSignals() { sigprocmask(SIG_SETMASK, &old_mask_, nullptr); }
  BlockedSignals(const BlockedSignals&) = delete;
  BlockedSignals& operator=(const BlockedSignals&) = delete;
  const sigset_t& signals() const { return signals_; }

 private:
  sigset_t signals_;
  sigset_t old_mask_;
};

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

// Reads every file the children would read -- the policy's model, the arena, the DDS profile,
// the security directory (config and starts files were read by the option parser) -- so that a
// bad one gets `sim`'s one-line error before anything is spawned.
void CheckFleetFiles(const CommonOptions& o, const dds::ParticipantOptions& dds,
                     const std::string& arena) {
  if (o.world.agents > 0) core::MakeOnboardPolicy(o.policy, o.model);
  if (!arena.empty()) core::robots::LoadArenaFile(arena);
  dds::ParticipantOptions checked = dds;
  // --secure without a folder: launch makes the identities itself (in its log folder) below.
  if (checked.secure && dds::SecurityDirFromFlagOrEnv(checked.security_dir).empty()) {
    checked.secure = false;
  }
  dds::CheckParticipantFiles(checked);
}

// What each role's failure does (--on-exit).
struct ExitPolicies {
  process::ExitPolicy agent = process::ExitPolicy::kRespawn;
  process::ExitPolicy station = process::ExitPolicy::kRespawn;
  process::ExitPolicy server = process::ExitPolicy::kRespawn;
};

// One launch, decided from its options before anything starts.
struct Launch {
  CommonOptions world;
  LaunchOptions options;
  ExitPolicies on_exit;
  bool tracked = false;     // robots: fire_server tracks their poses
  bool use_server = false;  // discovery through a Discovery Server
  int discovery_port = 0;
  std::string bin;   // where the node binaries are
  std::string work;  // logs, the server's result, its checkpoint, the nodes' events
  dds::ParticipantOptions child_dds;  // every child's DDS options
  std::string security_dir;           // "" = not secure

  std::string ServerJson() const { return work + "/fire_server.json"; }
  std::string Checkpoint() const { return work + "/fire_server.ckpt"; }
};

// What the supervised fleet did.
struct FleetRun {
  int exit_code = 0;
  bool completed = false;
  nlohmann::json memory;
  nlohmann::json exits = nlohmann::json::array();
  nlohmann::json respawns = nlohmann::json::array();
};

// Binds launch's own options (beside the world and DDS options) to `l`.
void AddLaunchOptions(po::options_description& desc, LaunchOptions& l) {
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
       "simulated actuation noise on v (m/s; core::robots::SetActuationNoise)");
  // clang-format on
}

// --on-exit ROLE=POLICY rules over the defaults (the server respawns only from a checkpoint).
ExitPolicies ParseExitPolicies(const std::vector<std::string>& rules, bool checkpoint) {
  ExitPolicies p;
  if (!checkpoint) p.server = process::ExitPolicy::kStop;
  for (const std::string& rule : rules) {
    const std::size_t eq = rule.find('=');
    FIREFLEET_THROW_UNLESS(eq != std::string::npos, "--on-exit expects ROLE=POLICY, got '", rule,
                           "'");
    const std::string role = rule.substr(0, eq);
    const process::ExitPolicy policy = process::ParseExitPolicy(rule.substr(eq + 1));
    if (role == "agent" || role == "uav_agent") {
      p.agent = policy;
    } else if (role == "station" || role == "base_station") {
      p.station = policy;
    } else if (role == "server" || role == "fire_server") {
      FIREFLEET_THROW_UNLESS(policy != process::ExitPolicy::kRespawn || checkpoint,
                             "--on-exit server=respawn needs the checkpoint (drop --no-checkpoint)");
      FIREFLEET_THROW_UNLESS(policy != process::ExitPolicy::kContinue,
                             "--on-exit server=continue: the run cannot continue without its world");
      p.server = policy;
    } else {
      throw Error("--on-exit: unknown role '" + role + "' (expected agent, station or server)");
    }
  }
  return p;
}

// The robots' options: a vehicle (lattice without an arena), a valid arena for a tracked run.
void CheckRobots(Launch& run) {
  LaunchOptions& l = run.options;
  if (l.vehicle.empty()) l.vehicle = l.arena.empty() ? "lattice" : "unicycle";
  run.tracked = core::robots::ParseVehicleKind(l.vehicle) != core::robots::VehicleKind::kLattice;
  FIREFLEET_THROW_UNLESS(!run.tracked || !l.arena.empty(), "--vehicle ", l.vehicle,
                         " needs --arena FILE");
  if (run.tracked) {
    l.arena = fs::absolute(l.arena).string();
    // Fails here, with the field named, rather than in every child.
    core::robots::Arena arena = core::robots::LoadArenaFile(l.arena);
    arena.Validate(run.world.world.forest.height);
    FIREFLEET_THROW_UNLESS(l.time_scale >= 0.0, "--time-scale must be >= 0, got ", l.time_scale);
  }
}

// The rest of the options' checks, and the choices that follow from them.
void CheckLaunchOptions(Launch& run) {
  LaunchOptions& l = run.options;
  FIREFLEET_THROW_UNLESS(l.episodes >= 1, "--episodes must be >= 1, got ", l.episodes);
  FIREFLEET_THROW_UNLESS(l.tau_period_ms >= 0, "--tau-period must be >= 0, got ", l.tau_period_ms);
  FIREFLEET_THROW_UNLESS(l.beacon_wait_ms >= 0 && l.command_timeout_ms >= 0,
                         "timeouts must be >= 0");
  run.on_exit = ParseExitPolicies(l.on_exit, l.checkpoint);
  if (l.discovery_server) l.discovery = "server";
  FIREFLEET_THROW_UNLESS(l.discovery == "simple" || l.discovery == "server" || l.discovery == "auto",
                         "--discovery must be simple, server or auto, got '", l.discovery, "'");
  run.use_server = l.discovery == "server" ||
                   (l.discovery == "auto" && run.world.world.agents >= kDiscoveryServerFrom);
  FIREFLEET_THROW_UNLESS(l.wait_viewers >= 0 && l.wait_viewers <= 1000,
                         "--wait-for-viewers must be in [0, 1000], got ", l.wait_viewers);
  FIREFLEET_THROW_UNLESS(l.discovery_port >= 0 && l.discovery_port <= 65535,
                         "--discovery-port must be in [0, 65535], got ", l.discovery_port);
  run.discovery_port = l.discovery_port > 0 ? l.discovery_port : 11811 + l.dds.domain_id;
  dds::ParseRadio(l.radio);  // one error line for a bad name
}

// Parses the command line into `world` (finished) and `l`; false when there is nothing to run
// (--help, --version, --dump-config).
bool ParseLaunch(int argc, char** argv, CommonOptions& world, LaunchOptions& l) {
  po::options_description desc("launch options");
  AddWorldOptions(desc, world);
  dds::AddDdsOptions(desc, l.dds, /*with_discovery_server=*/false);
  AddLaunchOptions(desc, l);
  po::variables_map vm;
  if (!ParseCommandLine(argc, argv, desc,
                        "usage: firefleet launch [options]\n"
                        "Runs the episode of `firefleet sim` as separate processes over DDS:\n"
                        "fire_server, base_station and one uav_agent per UAV.",
                        vm)) {
    return false;
  }
  if (!l.arena.empty() && vm["starts"].defaulted()) world.starts = "uniform";
  FinishWorldOptions(world);
  l.checkpoint = vm.count("no-checkpoint") == 0;
  return true;
}

// The node binaries' directory (--bin-dir, else firefleet's own), each checked.
std::string NodeBinDir(const std::string& bin_dir) {
  const std::string bin = bin_dir.empty() ? SelfDir() : bin_dir;
  for (const char* exe : {"fire_server", "uav_agent", "base_station"}) {
    FIREFLEET_THROW_UNLESS(access((bin + "/" + exe).c_str(), X_OK) == 0, "no executable ", bin,
                           "/", exe, " (build it, or pass --bin-dir)");
  }
  return bin;
}

// The log folder (--logs, else a fresh temp dir), cleared of an earlier run's result,
// checkpoint and event files.
std::string PrepareWorkDir(const Launch& run) {
  std::string work = run.options.log_dir;
  if (work.empty()) {
    char tmpl[] = "/tmp/firefleet-launch-XXXXXX";
    FIREFLEET_THROW_UNLESS(mkdtemp(tmpl) != nullptr, "cannot create a temp dir");
    work = tmpl;
  } else {
    fs::create_directories(work);
  }
  std::remove((work + "/fire_server.json").c_str());
  std::remove((work + "/fire_server.ckpt").c_str());
  // Each node appends its structured events (runtime/events) to <node>.events.jsonl.
  for (const auto& entry : fs::directory_iterator(work)) {
    const std::string name = entry.path().filename().string();
    if (name.size() > 13 && name.substr(name.size() - 13) == ".events.jsonl") {
      fs::remove(entry.path());
    }
  }
  return work;
}

// DDS Security: the identities folder (made in the log folder when --secure names none and
// the environment neither), with every identity of the fleet in it; "" when not secure.
std::string PrepareSecurity(const Launch& run) {
  const dds::ParticipantOptions& dds = run.options.dds;
  std::string security_dir = dds::SecurityDirFromFlagOrEnv(dds.security_dir);
  if (!dds.secure && security_dir.empty()) return "";
  if (security_dir.empty()) security_dir = run.work + "/security";
  security_dir = fs::absolute(security_dir).string();
  const int agents = run.world.world.agents;
  std::vector<std::string> identities = {"fire_server", "base_station", "observer"};
  for (int k = 0; k < agents; ++k) identities.push_back("agent_" + std::to_string(k));
  bool complete = true;
  for (const std::string& id : identities) {
    complete = complete && dds::MissingSecurityFiles(security_dir, id).empty();
  }
  if (!complete) {
    const std::string log = run.work + "/make-security.log";
    process::ChildProcess make({"/bin/bash", dds::MakeSecurityScript(), security_dir,
                                std::to_string(agents)},
                               {.log = log});
    make.Wait(600000);
    FIREFLEET_THROW_UNLESS(make.ExitedOk(), "cannot make the DDS security identities in ",
                           security_dir, " (see ", log, ")");
  }
  return security_dir;
}

// Every child's DDS options: launch's (domain, profile, faults), the Discovery Server and the
// security folder.
dds::ParticipantOptions ChildDds(const Launch& run) {
  dds::ParticipantOptions child = run.options.dds;
  if (run.use_server) child.discovery_server = "127.0.0.1:" + std::to_string(run.discovery_port);
  if (!run.security_dir.empty()) child.security_dir = run.security_dir;
  return child;
}

// The fleet's command lines (runtime/cli/fleet_plan.h) with the launch's waits.
cli::FleetPlan PlanLaunchFleet(const Launch& run) {
  const LaunchOptions& l = run.options;
  const cli::FleetTimings timings = cli::DeriveTimings({.agents = run.world.world.agents,
                                                        .radio = l.radio,
                                                        .tau_period_ms = l.tau_period_ms,
                                                        .beacon_wait_ms = l.beacon_wait_ms,
                                                        .command_timeout_ms = l.command_timeout_ms,
                                                        .join_timeout_ms = l.join_timeout_ms});
  cli::FleetSettings s;
  s.radio = l.radio;
  s.tau_period_ms = l.tau_period_ms;
  s.episodes = l.episodes;
  s.dds = run.child_dds;
  s.result_json = run.ServerJson();
  if (l.checkpoint) s.checkpoint = run.Checkpoint();
  s.events_dir = run.work;
  s.progress = !l.quiet;
  s.wait_viewers = l.wait_viewers;
  s.stock = l.stock;
  s.robots = {.vehicle = l.vehicle,
              .arena = l.arena,
              .time_scale = l.time_scale,
              .arrival_timeout_s = l.arrival_timeout_s,
              .pose_noise = l.pose_noise,
              .heading_noise = l.heading_noise,
              .actuation_noise = l.actuation_noise,
              .noise_seed = static_cast<std::uint64_t>(run.world.seed)};
  return cli::PlanFleet(run.world, timings, s);
}

// Starts the Discovery Server (when used), the station, the agents and fire_server; returns
// fire_server's index.
int StartFleet(const Launch& run, const cli::FleetPlan& plan, process::Supervisor& fleet) {
  if (run.use_server) {
    if (!run.options.quiet) {
      std::fprintf(stderr, "launch: %d agents: discovery through a Discovery Server on %s "
                   "(tools: --discovery-server %s)\n", run.world.world.agents,
                   run.child_dds.discovery_server.c_str(), run.child_dds.discovery_server.c_str());
    }
    // The server binary itself, not the `fastdds discovery` Python wrapper: stopping the
    // wrapper by its pid left its fast-discovery-server child running after every launch.
    fleet.Start({"discovery_server", -1,
                 {"/usr/bin/env", "fast-discovery-server", "-i", "0", "-l", "127.0.0.1", "-p",
                  std::to_string(run.discovery_port)},
                 {.log = run.work + "/discovery_server.log"},
                 process::ExitPolicy::kRespawn});
    usleep(500000);
  }
  fleet.Start({"base_station", -1, cli::Argv(run.bin + "/base_station", plan.station),
               {.log = run.work + "/base_station.log"},
               run.on_exit.station});
  for (const cli::UavAgentCommandLine& a : plan.agents) {
    fleet.Start({"uav_agent", a.id, cli::Argv(run.bin + "/uav_agent", a),
                 {.log = run.work + "/uav_agent_" + std::to_string(a.id) + ".log"},
                 run.on_exit.agent});
  }
  const int server_index = fleet.Start(
      {"fire_server", -1, cli::Argv(run.bin + "/fire_server", plan.server), {}, run.on_exit.server});
  if (!run.options.quiet) {
    std::fprintf(stderr,
                 "launch: started %d processes (fire_server, base_station, %d uav_agent) on DDS "
                 "domain %d; logs in %s\n",
                 fleet.size(), run.world.world.agents, run.options.dds.domain_id,
                 run.work.c_str());
  }
  return server_index;
}

// How the supervision loop ended.
struct Supervision {
  bool interrupted = false;  // SIGINT or SIGTERM
  bool stopped = false;      // a kStop child failed, or every agent was given up
  int agents_given_up = 0;
  std::string first_failure;  // the first failed child's error line, and its log
};

// Supervises until fire_server's exit ends the run: a child that fails is respawned, left out
// or ends the run, by its role's --on-exit policy; a signal stops everything. Every exit goes
// to `exits`, with the step of the world's last checkpoint.
Supervision Supervise(const Launch& run, int server_index, const sigset_t& signals,
                      process::Supervisor& fleet, nlohmann::json& exits) {
  const int agents = run.world.world.agents;
  Supervision sv;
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
      sv.interrupted = true;
      break;
    }
    sv.stopped = fleet.Poll();
    for (; exits_seen < fleet.exits().size(); ++exits_seen) {
      // Where the world was: the step of its last checkpoint (a model update).
      nlohmann::json e = ExitJson(fleet.exits()[exits_seen]);
      e["tau_checkpoint"] = CheckpointTau(run.Checkpoint());
      exits.push_back(e);
      const process::ExitRecord& r = fleet.exits()[exits_seen];
      const int child = fleet.Find(r.role, r.id);
      const std::string log = child >= 0 ? fleet.spec(child).spawn.log : "";
      if (sv.first_failure.empty() && !log.empty()) {
        sv.first_failure = r.role + (r.id >= 0 ? " " + std::to_string(r.id) : "") + ": '" +
                           FailureLine(log) + "'";
      }
      if (r.role == "uav_agent" && r.action == "give_up") ++sv.agents_given_up;
    }
    // Every agent failed at start and was given up: the fleet cannot step.
    if (agents > 0 && sv.agents_given_up == agents) {
      std::fprintf(stderr, "launch: error: every uav_agent failed and was given up; first %s "
                   "(logs in %s)\n", sv.first_failure.c_str(), run.work.c_str());
      sv.stopped = true;
      break;
    }
    if (sv.stopped || !fleet.Alive(server_index)) break;
  }
  return sv;
}

// Ends the run as the supervision left it (stops what still runs) and records its outcome.
void EndFleet(const Launch& run, const Supervision& sv, int server_index,
              process::Supervisor& fleet, FleetRun& out) {
  const int agents = run.world.world.agents;
  out.completed = !sv.interrupted && !sv.stopped && fleet.process(server_index).ExitedOk();
  if (sv.interrupted) {
    std::fprintf(stderr, "launch: interrupted; stopping %d processes\n", fleet.RunningCount());
    fleet.StopAll(3000);
    out.exit_code = 130;
  } else if (!out.completed) {
    if (sv.agents_given_up < agents || agents == 0) {
      std::fprintf(stderr,
                   "launch: error: the run ended before fire_server finished%s%s (logs in %s)\n",
                   sv.first_failure.empty() ? "" : "; first failure: ", sv.first_failure.c_str(),
                   run.work.c_str());
    }
    fleet.StopAll(3000);
    out.exit_code = 1;
  } else {
    // The server finished: agents and station exit on the last result; then stop leftovers.
    fleet.WaitAll(5000);
    fleet.StopAll(2000);
  }
  for (const process::RespawnRecord& r : fleet.respawns()) {
    out.respawns.push_back({{"role", r.role},
                            {"id", r.id < 0 ? nlohmann::json(nullptr) : nlohmann::json(r.id)},
                            {"pid", r.pid}, {"wall_s", r.wall_s}, {"attempt", r.attempt}});
  }
  // Agents that finished leave their shared-memory segments behind on purpose (see
  // uav_agent/main.cc); so do processes that died.
  process::CleanSharedMemory();
  out.memory = MemoryJson(fleet);
}

// Starts the fleet, supervises it to its end and stops it (`signals`: blocked, waited for).
FleetRun RunFleet(const Launch& run, const cli::FleetPlan& plan, const sigset_t& signals) {
  FleetRun out;
  process::Supervisor fleet;
  const int server_index = StartFleet(run, plan, fleet);
  const Supervision sv = Supervise(run, server_index, signals, fleet, out.exits);
  EndFleet(run, sv, server_index, fleet, out);
  return out;
}

// Every node's deviations (fallbacks that can change the episode), summed over the episodes.
nlohmann::json AllDeviations(const std::map<std::uint32_t, nlohmann::json>& by_episode) {
  nlohmann::json all = nlohmann::json::object();
  for (const auto& [episode, counts] : by_episode) events::AddDeviations(counts, &all);
  return all;
}

// The JSON of a run that did not complete: what happened, without an episode result.
nlohmann::json FailedRunJson(const Launch& run, const FleetRun& fleet, double wall) {
  const std::vector<nlohmann::json> node_events = events::ReadEventsInDir(run.work);
  return {{"completed", false}, {"exact", false},
          {"deviations", AllDeviations(events::DeviationsByEpisode(node_events))},
          {"exits", fleet.exits}, {"respawns", fleet.respawns}, {"wall_s", wall},
          {"events", events::EventCounts(node_events)},
          {"config", WorldToJson(run.world)}, {"logs", run.work}};
}

// fire_server's list of finished episodes, checked against the run.
nlohmann::json ServerEpisodes(const nlohmann::json& server, const Launch& run,
                              const FleetRun& fleet) {
  const nlohmann::json& list = server.at("episodes");
  // A respawned server reports the episodes it finished itself (from the one it resumed).
  FIREFLEET_THROW_UNLESS(!list.empty(), "fire_server finished no episode (", run.ServerJson(),
                         ")");
  FIREFLEET_THROW_UNLESS(
      static_cast<int>(list.size()) == run.options.episodes || !fleet.respawns.empty(),
      "fire_server finished ", list.size(), " of ", run.options.episodes, " episodes");
  return list;
}

// The launch's JSON: the first episode's `sim` fields, and what the processes did.
nlohmann::json ResultJson(const Launch& run, const FleetRun& fleet, double wall) {
  std::ifstream in(run.ServerJson());
  FIREFLEET_THROW_UNLESS(in.good(), "fire_server wrote no result (", run.ServerJson(), ")");
  const nlohmann::json server = nlohmann::json::parse(in);
  const nlohmann::json list = ServerEpisodes(server, run, fleet);
  // An episode is exact, and must equal `sim`, only without any deviation in any node's events.
  const std::vector<nlohmann::json> node_events = events::ReadEventsInDir(run.work);
  const std::map<std::uint32_t, nlohmann::json> deviations =
      events::DeviationsByEpisode(node_events);
  const nlohmann::json all_deviations = AllDeviations(deviations);
  nlohmann::json episodes = list;
  for (nlohmann::json& e : episodes) {
    const auto episode = static_cast<std::uint32_t>(e.at("seed").get<long long>() - run.world.seed);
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
  const int agents = run.world.world.agents;
  nlohmann::json j = episodes.at(0);
  j["deviations"] = all_deviations;
  j["exact"] = all_deviations.empty();
  j["outcome"] = OutcomeName(j.at("f").get<double>());
  j["processes"] = agents + 2 + (run.use_server ? 1 : 0);
  j["discovery"] = run.use_server ? "server" : "simple";
  j["wall_s"] = wall;
  j["tau_per_s"] = stepping_s > 0 ? steps / stepping_s : 0.0;
  j["agent_steps_per_s"] = stepping_s > 0 ? steps * agents / stepping_s : 0.0;
  j["rejects"] = server.at("rejects");
  j["discovery_s"] = list.at(0).at("discovery_s");
  j["rss_kb"] = fleet.memory;
  j["secure"] = !run.security_dir.empty();
  j["config"] = WorldToJson(run.world);
  j["completed"] = fleet.completed;
  j["exits"] = fleet.exits;
  j["respawns"] = fleet.respawns;
  // What the nodes reported (given_up, taken_back, rejoined, resumed, replayed, refilled, ...),
  // and what each refused, by reason (each node's last "rejects" record).
  j["events"] = events::EventCounts(node_events);
  nlohmann::json node_rejects = nlohmann::json::object();
  for (const nlohmann::json& e : node_events) {
    if (e.value("event", "") == "rejects") node_rejects[e.value("node", "?")] = e.value("by_reason", "");
  }
  j["node_rejects"] = node_rejects;
  j["vehicle"] = run.options.vehicle;
  if (run.tracked) {
    j["arena"] = run.options.arena;
    j["time_scale"] = run.options.time_scale;
  }
  if (run.options.episodes > 1) {
    j["episodes"] = episodes;
    j["mean_f"] = sum_f / run.options.episodes;
  }
  return j;
}

// The outcome on stdout, `sim`'s lines first.
void PrintOutcome(const Launch& run, const nlohmann::json& j) {
  const int agents = run.world.world.agents;
  std::printf("seed: %lld\nagents: %d\npolicy: %s\nprocesses: %d\nf: %.4f\noutcome: %s\n"
              "healthy: %d\non_fire: %d\nburnt: %d\nt_final: %d\ntau_final: %lld\n"
              "forest_digest: %s\nwall_s: %.2f\ntau_per_s: %.1f\n",
              run.world.seed, agents, run.world.policy.c_str(), agents + 2,
              j.at("f").get<double>(), j.at("outcome").get<std::string>().c_str(),
              j.at("healthy").get<int>(), j.at("on_fire").get<int>(), j.at("burnt").get<int>(),
              j.at("t_final").get<int>(), j.at("tau_final").get<long long>(),
              j.at("forest_digest").get<std::string>().c_str(), j.at("wall_s").get<double>(),
              j.at("tau_per_s").get<double>());
  if (run.options.episodes > 1) {
    std::printf("episodes: %d\nmean_f: %.4f\n", run.options.episodes, j.at("mean_f").get<double>());
  }
  const bool exact = j.at("exact").get<bool>();
  std::printf("exact: %s\n", exact ? "true" : "false");
  if (!exact) std::printf("deviations: %s\n", j.at("deviations").dump().c_str());
  if (run.tracked && j.contains("sim_time_s")) {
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
  const nlohmann::json& exits = j.at("exits");
  if (!exits.empty()) {
    std::printf("exits: %zu (respawns: %zu)\n", exits.size(), j.at("respawns").size());
  }
}

}  // namespace

int RunLaunch(int argc, char** argv) {
  CommonOptions world;
  LaunchOptions options;
  if (!ParseLaunch(argc, argv, world, options)) return 0;
  return RunLaunch(world, options);
}

int RunLaunch(const CommonOptions& world, const LaunchOptions& options) {
  Launch run{.world = world, .options = options};
  FIREFLEET_THROW_UNLESS(run.world.policy != "madqn" || run.world.world.agents > 0,
                         "madqn needs agents");
  CheckRobots(run);
  CheckLaunchOptions(run);
  CheckFleetFiles(run.world, run.options.dds, run.options.arena);
  run.bin = NodeBinDir(run.options.bin_dir);
  run.work = PrepareWorkDir(run);
  const BlockedSignals blocked;
  run.security_dir = PrepareSecurity(run);
  run.child_dds = ChildDds(run);
  const cli::FleetPlan plan = PlanLaunchFleet(run);

  const double start = NowSeconds();
  const FleetRun fleet = RunFleet(run, plan, blocked.signals());
  const double wall = NowSeconds() - start;
  if (fleet.exit_code != 0) {
    WriteJson(FailedRunJson(run, fleet, wall), run.world.json);
    return fleet.exit_code;
  }
  const nlohmann::json j = ResultJson(run, fleet, wall);
  PrintOutcome(run, j);
  WriteJson(j, run.world.json);
  return 0;
}

}  // namespace firefleet::tools
