// firefleet campaign: the fault matrix. For every seed and every cell (a fault applied during
// one episode) it runs fire_server, base_station and one uav_agent per UAV as separate
// processes in a private network namespace with its own /dev/shm (one per cell, so cells cannot
// disturb each other or anything else), applies the fault, and records: completed?, agent-steps
// lost (no command: hover), f against the fault-free in-process run of the same seed, whether
// the digest is the fault-free one, stalls (agents the server gave up waiting for) and crashes.
// Every cell has a deadline; at the deadline its whole process group is killed.
//
// Cells: none, loss5, loss20, loss40 (send-side loss on every process: every link loses that
// fraction), delay50, delay200 (every message held that long), dup10, server_restart (SIGKILL
// mid-episode, restart from the checkpoint), station_down (SIGKILL for 5 s then restart, with
// capacity 10 so that agents need refills), agent_kill (SIGKILL one agent for good).
// Loss, delay and duplication come from the Fast DDS fault transport
// (runtime/dds/fault_transport.h) over UDP on loopback (deploy/faultlab/firefleet_faults.xml).
//
// Lab cells put every process on its own virtual host (deploy/faultlab/lab.sh: one network
// namespace per process, veth pairs to a bridge, all inside the cell's private namespaces) and
// apply the fault to the links: cap64 (HTB, 64 kbit/s each way on every agent's link, like an
// HF radio), partition (a third of the agents cut off from every other host for kPartitionS s
// from a third of the way in, then healed) and netloss20 (nftables, 20 % of the packets on every
// agent's link dropped in each direction). `--lab` runs the other cells on lab hosts too, and
// `--tau-period` runs every cell paced (wall clock), as a deployment runs.
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <csignal>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/core/check.h"
#include "runtime/core/data_paths.h"
#include "runtime/process/supervisor.h"
#include "runtime/core/checkpoint.h"
#include "runtime/core/policy.h"
#include "runtime/core/simulator.h"
#include "runtime/dds/convert.h"
#include "runtime/core/learning/policy_factory.h"
#include "runtime/events/event_log.h"
#include "tools/campaign_command_lines.h"
#include "tools/commands.h"
#include "tools/world_options.h"

namespace firefleet::tools {

namespace {

namespace fs = std::filesystem;
namespace po = boost::program_options;
using Clock = std::chrono::steady_clock;

// One column of the matrix.
struct Cell {
  std::string name{};
  std::string faults{};  // FIREFLEET_FAULTS for every process ("" = none)
  int capacity = -1;    // overrides --capacity when >= 0
  bool server_restart = false;
  bool station_down = false;
  bool agent_kill = false;
  // SIGSTOP of this role ("server", "station", "agent": the middle one), SIGCONT 0.5, 2 or 5 s
  // later, at a moment drawn from the seed: a slow process must cost time, not the outcome.
  std::string stall{};
  // Lab faults (every process on its own lab host).
  std::string cap{};       // HTB rate on every agent host's link, each way ("" = none)
  int link_loss = 0;       // nftables loss % on every agent host's link, each way
  bool partition = false;  // a third of the agents cut off for kPartitionS s, then healed
  int pace_ms = 0;         // paced at this period unless --tau-period says otherwise
  bool discovery_server = false;  // discovery through a Discovery Server on the server's host
  std::string radio{};            // forces --radio ("" = the campaign's)

  bool NeedsLab() const { return !cap.empty() || link_loss > 0 || partition; }
};

// How long the partition cell keeps its agents cut off: longer than fire_server's agent
// timeout (10 s here), so the server gives up on them and must take them back after the heal.
constexpr int kPartitionS = 12;

const std::vector<Cell>& AllCells() {
  static const std::vector<Cell> cells = {
      {.name = "none"},
      {.name = "loss5", .faults = "loss=5"},
      {.name = "loss20", .faults = "loss=20"},
      {.name = "loss40", .faults = "loss=40"},
      {.name = "delay50", .faults = "delay=50"},
      {.name = "delay200", .faults = "delay=200"},
      {.name = "dup10", .faults = "dup=10"},
      {.name = "server_restart", .server_restart = true},
      {.name = "station_down", .capacity = 10, .station_down = true},
      {.name = "agent_kill", .agent_kill = true},
      {.name = "stall_server", .stall = "server"},
      {.name = "stall_station", .capacity = 10, .stall = "station"},
      {.name = "stall_agent", .stall = "agent"},
      // The HF radio: what agents send each other and the station, capped; the simulator's
      // link (camera images, commands: fire_server's host) at full speed. Beacons go agent to
      // agent (direct radio), discovery through a Discovery Server on fire_server's host
      // (docs/faults.md: simple discovery alone needs ~250 kB per agent).
      {.name = "cap64", .cap = "64kbit", .discovery_server = true, .radio = "direct"},
      // Paced: in lock-step the other agents would finish the episode before the heal.
      {.name = "partition", .partition = true, .pace_ms = 100},
      {.name = "netloss20", .link_loss = 20},
  };

  return cells;
}

struct CampaignOptions {
  CommonOptions world;
  std::string seeds = "1,2,3";
  std::string cells = "none,loss5,loss20,loss40,delay50,delay200,dup10,server_restart,"
                      "station_down,agent_kill,stall_server,stall_station,stall_agent,cap64,"
                      "partition,netloss20";
  int deadline_s = 240;
  std::string markdown;
  std::string work_dir = "/tmp/firefleet-campaign";
  int domain = 90;
  bool lab = false;       // every cell on lab hosts (lab cells always are)
  bool discovery_server = false;  // every lab cell discovers through a Discovery Server
  int tau_period_ms = 0;  // paced cells (0 = lock-step)
  std::string radio = "relay";
  bool quiet = false;  // no per-cell progress lines
};

// One finished cell.
struct CellResult {
  std::string cell;
  long long seed = 0;
  bool completed = false;
  bool timed_out = false;
  long long steps_lost = 0;
  double f = -1;
  double f_ref = -1;
  bool digest_match = false;
  int stalls = 0;
  int taken_back = 0;  // agents the server had given up on and waited for again
  int crashes = 0;
  // No fallback that can change the episode happened (then the digest must be the fault-free
  // one); otherwise the deviations say which ({kind: count}, every node's events).
  bool exact = false;
  nlohmann::json deviations = nlohmann::json::object();
  long long tau_final = 0;
  long long tau_ref = 0;
  double wall_s = 0;
  std::string note;
};

nlohmann::json ToJson(const CellResult& r) {
  return {{"cell", r.cell},         {"seed", r.seed},           {"completed", r.completed},
          {"timed_out", r.timed_out}, {"steps_lost", r.steps_lost}, {"f", r.f},
          {"f_ref", r.f_ref},       {"digest_match", r.digest_match}, {"stalls", r.stalls},
          {"taken_back", r.taken_back},
          {"exact", r.exact},       {"deviations", r.deviations},
          {"crashes", r.crashes},   {"tau_final", r.tau_final}, {"tau_ref", r.tau_ref},
          {"wall_s", r.wall_s},     {"note", r.note}};
}

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// deploy/faultlab/lab.sh, installed or in the source tree (runtime/core/data_paths.h).
std::string LabScript() { return core::FindSharedFile("faultlab/lab.sh", "deploy/faultlab/lab.sh"); }

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int CheckpointT(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return -1;
  try {
    return core::LoadCheckpointFile(path).t;
  } catch (const std::exception&) {
    return -1;
  }
}

// The fault lab of one cell: deploy/faultlab/lab.sh with the cell's own state directory, run
// inside the cell's private network and mount namespaces (a private /run/netns, so the lab
// hosts of concurrent cells never meet and vanish with the cell).
class Lab {
 public:
  // `discovery_server`: the profile makes every participant a client of a Discovery Server on
  // host srv.
  Lab(const std::string& dir, int agents, bool discovery_server) : log_(dir + "/lab.log") {
    std::error_code ec;
    fs::create_directories("/run/netns", ec);
    FIREFLEET_THROW_UNLESS(mount("tmpfs", "/run/netns", "tmpfs", 0, "size=1m") == 0,
                           "campaign: cannot mount a private /run/netns");
    setenv("FIREFLEET_LAB_STATE", (dir + "/lab").c_str(), 1);
    std::string names = "srv stn";
    for (int k = 0; k < agents; ++k) (names += ' ') += AgentHost(k);
    Run("up " + names);
    profile_ = dir + "/lab.xml";
    Run("profile " + profile_ + (discovery_server ? " srv" : ""));
    std::ifstream hosts(dir + "/lab/hosts");
    std::string name, address;
    while (hosts >> name >> address) addresses_.emplace_back(name, address);
  }
  std::string Address(const std::string& name) const {
    for (const auto& [n, a] : addresses_) {
      if (n == name) return a;
    }
    FIREFLEET_THROW("campaign: no lab host ", name);
  }
  static std::string AgentHost(int k) {
    char name[16];
    std::snprintf(name, sizeof name, "a%d", k);
    return name;
  }
  // The network namespace of lab host `name` (lab.sh's naming).
  static std::string Netns(const std::string& name) { return "ff-" + name; }
  const std::string& profile() const { return profile_; }
  // Bytes host `name`'s link has sent and received so far.
  std::pair<long long, long long> Bytes(const std::string& name) const {
    const std::string cmd =
        LabScript() + " bytes " + name;
    long long tx = -1, rx = -1;
    if (FILE* p = popen(cmd.c_str(), "r")) {
      if (std::fscanf(p, "%lld %lld", &tx, &rx) != 2) tx = rx = -1;
      pclose(p);
    }
    return {tx, rx};
  }
  // Runs `lab.sh ARGS`; throws when it fails.
  void Run(const std::string& args) const {
    const std::string cmd = LabScript() + " " + args + " >> " + log_ + " 2>&1";
    FIREFLEET_THROW_UNLESS(std::system(cmd.c_str()) == 0, "campaign: lab.sh ", args,
                           " failed (see ", log_, ")");
  }

 private:
  std::string log_;
  std::string profile_;
  std::vector<std::pair<std::string, std::string>> addresses_;
};

// The network of one cell: the fault lab's hosts (lab cells, --lab) with their link faults,
// the DDS profile every process reads, and whether discovery goes through a Discovery Server.
struct CellNetwork {
  std::unique_ptr<Lab> lab;  // null: every process in the cell's own namespace
  std::string profile;
  bool discovery_server = false;
};

CellNetwork SetUpNetwork(const CampaignOptions& o, const Cell& cell, int agents,
                         const std::string& dir) {
  CellNetwork net;
  net.profile = core::FindSharedFile("faultlab/firefleet_faults.xml",
                                     "deploy/faultlab/firefleet_faults.xml");
  if (!o.lab && !cell.NeedsLab()) return net;
  net.discovery_server = o.discovery_server || cell.discovery_server;
  net.lab = std::make_unique<Lab>(dir, agents, net.discovery_server);
  net.profile = net.lab->profile();
  for (int k = 0; k < agents; ++k) {
    if (!cell.cap.empty()) net.lab->Run("cap " + Lab::AgentHost(k) + " " + cell.cap + " srv");
    if (cell.link_loss > 0) {
      net.lab->Run("loss " + Lab::AgentHost(k) + " " + std::to_string(cell.link_loss));
    }
  }
  return net;
}

// The environment every process of the cell inherits: the profile and the cell's send-side
// faults (seeded by the cell's seed).
void SetCellEnvironment(const Cell& cell, long long seed, const std::string& profile) {
  setenv("FIREFLEET_DDS_PROFILE", profile.c_str(), 1);
  if (cell.faults.empty()) {
    unsetenv("FIREFLEET_FAULTS");
  } else {
    setenv("FIREFLEET_FAULTS", (cell.faults + ",seed=" + std::to_string(seed)).c_str(), 1);
  }
}

// The cell's processes, as indices into its Supervisor (discovery -1 when not started).
struct CellFleet {
  int server = -1;
  int station = -1;
  std::vector<int> agents;
  int discovery = -1;
};

// "fire_server", "base_station", "uav_agent_3": a cell process's name in its events.log.
std::string ProcessName(const process::Supervisor& fleet, int index) {
  const process::ChildSpec& spec = fleet.spec(index);
  return spec.id < 0 ? spec.role : spec.role + "_" + std::to_string(spec.id);
}

// Starts the cell's processes (each on its lab host, if any), none of them respawned: the
// campaign kills and restarts them itself.
CellFleet StartCell(const cli::FleetPlan& plan, const CellNetwork& net, const std::string& dir,
                    process::Supervisor& fleet) {
  const auto host = [&](const std::string& name) {
    return net.lab ? Lab::Netns(name) : std::string();
  };
  const auto spawn = [&](const std::string& log, const std::string& name) {
    return process::SpawnOptions{.log = dir + "/" + log, .append_log = true, .netns = host(name)};
  };
  constexpr process::ExitPolicy kLeft = process::ExitPolicy::kContinue;
  const std::string bin = core::ExecutableDir();
  CellFleet cf;
  if (net.discovery_server) {
    // The binary, not the `fastdds discovery` wrapper (which left it running).
    cf.discovery = fleet.Start({"discovery_server", -1,
                                {"/usr/bin/env", "fast-discovery-server", "-i", "0", "-l",
                                 net.lab->Address("srv"), "-p", "11811"},
                                spawn("discovery.log", "srv"), kLeft});
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  cf.station = fleet.Start({"base_station", -1, cli::Argv(bin + "/base_station", plan.station),
                            spawn("station.log", "stn"), kLeft});
  for (const cli::UavAgentCommandLine& a : plan.agents) {
    cf.agents.push_back(fleet.Start({"uav_agent", a.id, cli::Argv(bin + "/uav_agent", a),
                                     spawn("agent" + std::to_string(a.id) + ".log",
                                           Lab::AgentHost(a.id)),
                                     kLeft}));
  }
  cf.server = fleet.Start({"fire_server", -1, cli::Argv(bin + "/fire_server", plan.server),
                           spawn("server.log", "srv"), kLeft});
  return cf;
}

// The cell's timed fault (a kill, a stop, a partition) and its undoing, driven from the
// cell's loop; what it did goes to the cell's events.log.
class CellFaults {
 public:
  CellFaults(const Cell& cell, long long seed, int ref_t_final, int agents,
             const std::string& dir)
      : cell_(cell), events_(dir + "/events.log"), start_(Clock::now()) {
    // Stall cells: the moment (a model update in the first half) and the length from the seed.
    std::mt19937_64 stall_rng(static_cast<std::uint64_t>(seed) * 7919 + 21);
    const int stall_t = 1 + static_cast<int>(stall_rng() % static_cast<std::uint64_t>(
                                                 std::max(1, ref_t_final / 2)));
    stall_ms_ = std::array<int, 3>{500, 2000, 5000}[stall_rng() % 3];
    fault_t_ = cell.stall.empty() ? std::max(1, ref_t_final / 3) : stall_t;
    timed_ = cell.server_restart || cell.station_down || cell.agent_kill || cell.partition ||
             !cell.stall.empty();
    for (int k = 0; k < std::max(1, agents / 3); ++k) (cut_off_ += ' ') += Lab::AgentHost(k);
  }

  Clock::time_point start() const { return start_; }
  bool pending() const { return timed_ && !done_; }
  // A process the campaign took away on purpose and will give back (then the run goes on).
  bool Holds(int index) const { return index == to_restart_ || index == stalled_; }

  // What the campaign did and when (seconds since the start, the world's last checkpointed t).
  void Event(const std::string& what, const std::string& checkpoint) {
    events_ << std::chrono::duration<double>(Clock::now() - start_).count() << " s, t "
            << CheckpointT(checkpoint) << ": " << what << std::endl;
  }

  // Gives back what is due: a restart, a SIGCONT, the heal of the partition.
  void Undo(process::Supervisor& fleet, const Lab* lab, const std::string& checkpoint) {
    const Clock::time_point now = Clock::now();
    if (to_restart_ >= 0 && now >= restart_at_) {
      fleet.Restart(to_restart_);  // the same command line
      Event(ProcessName(fleet, to_restart_) + " restarted", checkpoint);
      to_restart_ = -1;
    }
    if (stalled_ >= 0 && now >= continue_at_) {
      fleet.process(stalled_).Signal(SIGCONT);
      Event(ProcessName(fleet, stalled_) + " continued", checkpoint);
      stalled_ = -1;
    }
    if (partitioned_ && now >= heal_at_) {
      lab->Run("heal");
      partitioned_ = false;
      Event("healed", checkpoint);
    }
  }

  // Applies the cell's fault once the world has reached model update `t_now`.
  void MaybeInject(int t_now, process::Supervisor& fleet, const CellFleet& cf, const Lab* lab,
                   const std::string& checkpoint) {
    if (!pending() || t_now < fault_t_) return;
    done_ = true;
    const auto middle_agent = [&] { return cf.agents[cf.agents.size() / 2]; };
    if (!cell_.stall.empty()) {
      stalled_ = cell_.stall == "server" ? cf.server
                 : cell_.stall == "station" ? cf.station
                                            : middle_agent();
      fleet.process(stalled_).Signal(SIGSTOP);
      Event(ProcessName(fleet, stalled_) + " stopped for " + std::to_string(stall_ms_) + " ms",
            checkpoint);
      continue_at_ = Clock::now() + std::chrono::milliseconds(stall_ms_);
    } else if (cell_.partition) {
      Event("partition" + cut_off_, checkpoint);
      lab->Run("partition 0" + cut_off_);
      Event("partitioned", checkpoint);
      partitioned_ = true;
      heal_at_ = Clock::now() + std::chrono::seconds(kPartitionS);
    } else if (cell_.server_restart) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));  // between two updates
      fleet.process(cf.server).Kill();
      Event("fire_server killed", checkpoint);
      to_restart_ = cf.server;
      restart_at_ = Clock::now() + std::chrono::seconds(2);
    } else if (cell_.station_down) {
      fleet.process(cf.station).Kill();
      Event("base_station killed", checkpoint);
      to_restart_ = cf.station;
      restart_at_ = Clock::now() + std::chrono::seconds(5);
    } else {
      fleet.process(middle_agent()).Kill();
      Event(ProcessName(fleet, middle_agent()) + " killed", checkpoint);
    }
  }

  // A process still stopped when the cell ends gets its SIGCONT.
  void ContinueStalled(process::Supervisor& fleet) {
    if (stalled_ >= 0) fleet.process(stalled_).Signal(SIGCONT);
  }

  // What was done, for the cell's note ("" when nothing was).
  std::string Note() const {
    if (!timed_ || !done_) return "";
    const std::string at = " at t " + std::to_string(fault_t_);
    if (!cell_.stall.empty()) return cell_.stall + " stopped " + std::to_string(stall_ms_) + " ms" + at;
    if (cell_.server_restart) return "server killed" + at;
    if (cell_.station_down) return "station down 5 s from t " + std::to_string(fault_t_);
    if (cell_.partition) {
      return "agents" + cut_off_ + " cut off " + std::to_string(kPartitionS) + " s from t " +
             std::to_string(fault_t_);
    }
    return "agent killed" + at;
  }

 private:
  const Cell& cell_;
  std::ofstream events_;
  Clock::time_point start_;
  int stall_ms_ = 0;
  int fault_t_ = 1;
  bool timed_ = false;
  bool done_ = false;
  std::string cut_off_;  // the partitioned agents' hosts
  int to_restart_ = -1;
  Clock::time_point restart_at_{};
  int stalled_ = -1;
  Clock::time_point continue_at_{};
  bool partitioned_ = false;
  Clock::time_point heal_at_{};
};

// Runs the cell until fire_server ends (and is not being restarted or stopped by the
// campaign) or the deadline: the fault at its moment, and on lab hosts the traffic discovery
// cost. Returns the seconds it ran.
double DriveCell(const CampaignOptions& o, const CellNetwork& net, const std::string& checkpoint,
                 const CellFleet& cf, CellFaults& faults, process::Supervisor& fleet) {
  const Lab* lab = net.lab.get();
  const Clock::time_point deadline = faults.start() + std::chrono::seconds(o.deadline_s);
  bool first_update = false;
  while (Clock::now() < deadline) {
    fleet.Poll();
    faults.Undo(fleet, lab, checkpoint);
    if (!fleet.Running(cf.server) && !faults.Holds(cf.server)) break;
    // The world's last checkpointed model update, read (parsed from disk) at most once a poll.
    const bool watch_t = (lab && !first_update) || faults.pending();
    const int t_now = watch_t ? CheckpointT(checkpoint) : -1;
    if (lab && !first_update && t_now >= 1) {
      first_update = true;  // discovery is over: what did it cost?
      const auto [tx, rx] = lab->Bytes(Lab::AgentHost(0));
      faults.Event("first model update; bytes so far: a0 sent " + std::to_string(tx) +
                       " received " + std::to_string(rx),
                   checkpoint);
    }
    faults.MaybeInject(t_now, fleet, cf, lab, checkpoint);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  faults.ContinueStalled(fleet);  // the deadline came first
  return std::chrono::duration<double>(Clock::now() - faults.start()).count();
}

// Stops the cell: fire_server at once, the agents once they left on the result (10 s grace),
// then the rest. Returns the processes that failed on their own (not killed by the campaign).
int StopCell(const CellFleet& cf, process::Supervisor& fleet) {
  fleet.process(cf.server).Kill();
  const Clock::time_point grace = Clock::now() + std::chrono::seconds(10);
  for (const int a : cf.agents) {
    while (fleet.Running(a) && Clock::now() < grace) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    fleet.process(a).Kill();
  }
  fleet.process(cf.station).Kill();
  if (cf.discovery >= 0) fleet.process(cf.discovery).Kill();
  fleet.Poll();
  return static_cast<int>(fleet.exits().size());
}

// What the agents' links carried (discovery included), against an HF radio's 64 kbit/s; the
// totals go to the events.log.
std::string LinkTraffic(const Lab& lab, int agents, double wall_s, CellFaults& faults,
                        const std::string& checkpoint) {
  long long tx = 0, rx = 0;
  for (int k = 0; k < agents; ++k) {
    const auto [t, x] = lab.Bytes(Lab::AgentHost(k));
    tx += t;
    rx += x;
  }
  const auto [stx, srx] = lab.Bytes("srv");
  faults.Event("bytes: agents' links sent " + std::to_string(tx) + " received " +
                   std::to_string(rx) + ", fire_server's sent " + std::to_string(stx) +
                   " received " + std::to_string(srx),
               checkpoint);
  const double kbit_s = 8.0 / 1000.0 / std::max(1e-9, wall_s) / agents;
  char buf[96];
  std::snprintf(buf, sizeof buf, "agent link %.1f kbit/s out %.1f in", tx * kbit_s, rx * kbit_s);
  return buf;
}

// The nodes' events of the cell: stalls, agents taken back, deviations.
void ReadCellEvents(const std::string& dir, CellResult& r) {
  const std::vector<nlohmann::json> node_events =
      events::ReadEvents(dir + "/fire_server.events.jsonl");
  r.stalls = events::CountEvents(node_events, "given_up");
  r.taken_back = events::CountEvents(node_events, "taken_back");
  for (const auto& [episode, counts] :
       events::DeviationsByEpisode(events::ReadEventsInDir(dir))) {
    events::AddDeviations(counts, &r.deviations);
  }
  r.exact = r.deviations.empty();
}

// fire_server's result against the fault-free reference (not completed without one).
void ReadServerResult(const std::string& json, const core::EpisodeResult& ref, CellResult& r) {
  try {
    const nlohmann::json j = nlohmann::json::parse(ReadText(json));
    const nlohmann::json& e = j.at("episodes").at(0);
    r.completed = true;
    r.f = e.at("f").get<double>();
    r.steps_lost = e.at("missed_commands").get<long long>();
    r.tau_final = e.at("tau_final").get<long long>();
    r.digest_match = e.at("forest_digest").get<std::string>() == ref.forest_digest;
    if (e.contains("resumed_tau") && e.at("resumed_tau").get<long long>() >= 0) {
      r.note += ", resumed at tau " + std::to_string(e.at("resumed_tau").get<long long>());
    }
  } catch (const std::exception&) {
    r.completed = false;
  }
}

// Runs one cell in the current (already private) namespace: the fault-free in-process
// reference, the cell's network and processes, its fault, and what came of it.
CellResult RunCellHere(const CampaignOptions& o, const Cell& cell, long long seed,
                       const std::string& dir) {
  CellResult r;
  r.cell = cell.name;
  r.seed = seed;
  const core::WorldConfig config = CellWorld(o.world, cell.capacity);
  core::HeuristicPolicy policy;
  const core::EpisodeResult ref = core::RunEpisode(config, static_cast<std::uint64_t>(seed), &policy);
  r.f_ref = ref.f;
  r.tau_ref = ref.tau_final;

  const CellNetwork net = SetUpNetwork(o, cell, config.agents, dir);
  SetCellEnvironment(cell, seed, net.profile);
  const int tau_period = o.tau_period_ms > 0 ? o.tau_period_ms : cell.pace_ms;
  const CellCommandLines plan =
      MakeCellCommandLines(o.world, {.seed = seed,
                                     .capacity = cell.capacity,
                                     .domain = o.domain,
                                     .radio = cell.radio.empty() ? o.radio : cell.radio,
                                     .tau_period_ms = tau_period,
                                     .capped_radio = !cell.cap.empty(),
                                     .checkpoint = dir + "/world.ffwc",
                                     .json = dir + "/server.json",
                                     .events_dir = dir});
  const std::string& checkpoint = plan.server.checkpoint;

  process::Supervisor fleet({.label = "campaign"});
  const CellFleet cf = StartCell(plan, net, dir, fleet);
  CellFaults faults(cell, seed, ref.t_final, config.agents, dir);
  r.wall_s = DriveCell(o, net, checkpoint, cf, faults, fleet);
  r.timed_out = fleet.Running(cf.server);
  r.crashes = StopCell(cf, fleet);
  const std::string link_note =
      net.lab ? LinkTraffic(*net.lab, config.agents, r.wall_s, faults, checkpoint) : "";
  ReadCellEvents(dir, r);

  r.note = faults.Note();
  if (r.taken_back > 0) {
    r.note += (r.note.empty() ? "" : ", ") + std::to_string(r.taken_back) + " taken back";
  }
  if (net.lab) r.note += (r.note.empty() ? "lab hosts, " : ", lab hosts, ") + link_note;
  if (net.discovery_server) r.note += ", discovery server";
  if (tau_period > 0) r.note += ", paced " + std::to_string(tau_period) + " ms";
  ReadServerResult(plan.server.world.json, ref, r);
  return r;
}

// Forks a child that enters a private network + mount namespace (own /dev/shm, loopback up)
// and runs the cell there; kills its whole process group at the deadline.
CellResult RunCell(const CampaignOptions& o, const Cell& cell, long long seed) {
  const std::string dir = o.work_dir + "/" + cell.name + "-seed" + std::to_string(seed);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string result_file = dir + "/cell.json";
  const std::string error_file = dir + "/cell.error";
  const pid_t child = fork();
  FIREFLEET_THROW_UNLESS(child >= 0, "fork failed");
  if (child == 0) {
    setpgid(0, 0);
    int status = 1;
    try {
      FIREFLEET_THROW_UNLESS(unshare(CLONE_NEWNET | CLONE_NEWNS) == 0,
                             "campaign: unshare(network, mount) failed: run as root");
      // Without this the cell's mounts (/dev/shm, /run/netns) would propagate to the host.
      if (mount("none", "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0) {
        const int err = errno;
        throw Error(std::string("campaign: cannot make the cell's mounts private (mount / "
                                "MS_PRIVATE: ") +
                    std::strerror(err) + ")" +
                    (err == EINVAL ? "; / is not a mount point here (a chroot?): run the "
                                     "campaign where / is one, e.g. bind-mount the chroot's "
                                     "root onto itself before entering it"
                                   : ""));
      }
      FIREFLEET_THROW_UNLESS(
          mount("tmpfs", "/dev/shm", "tmpfs", 0, "size=512m") == 0,
          "campaign: cannot mount a private /dev/shm");
      FIREFLEET_THROW_UNLESS(std::system("ip link set lo up") == 0, "campaign: ip link set lo up failed");
      const CellResult r = RunCellHere(o, cell, seed, dir);
      std::ofstream(result_file) << ToJson(r).dump();
      status = 0;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "firefleet campaign: cell %s seed %lld: %s\n", cell.name.c_str(), seed,
                   e.what());
      std::ofstream(error_file) << e.what();  // the reason, for the cell's note
    }
    std::fflush(nullptr);
    _exit(status);
  }
  setpgid(child, child);
  const Clock::time_point hard = Clock::now() + std::chrono::seconds(o.deadline_s + 40);
  int status = 0;
  bool exited = false;
  while (!exited && Clock::now() < hard) {
    exited = waitpid(child, &status, WNOHANG) == child;
    if (!exited) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (!exited) {
    kill(-child, SIGKILL);
    waitpid(child, &status, 0);
  }
  kill(-child, SIGKILL);  // anything of the cell still alive
  CellResult r;
  r.cell = cell.name;
  r.seed = seed;
  try {
    const nlohmann::json j = nlohmann::json::parse(ReadText(result_file));
    r.completed = j.at("completed");
    r.timed_out = j.at("timed_out");
    r.steps_lost = j.at("steps_lost");
    r.f = j.at("f");
    r.f_ref = j.at("f_ref");
    r.digest_match = j.at("digest_match");
    r.stalls = j.at("stalls");
    r.taken_back = j.at("taken_back");
    r.exact = j.at("exact");
    r.deviations = j.at("deviations");
    r.crashes = j.at("crashes");
    r.tau_final = j.at("tau_final");
    r.tau_ref = j.at("tau_ref");
    r.wall_s = j.at("wall_s");
    r.note = j.at("note");
  } catch (const std::exception&) {
    r.timed_out = !exited;
    const std::string reason = ReadText(error_file);
    r.note = !exited          ? "cell killed at the hard deadline"
             : reason.empty() ? "cell failed (see " + dir + ")"
                              : "cell failed: " + reason;
  }
  return r;
}

// "refill_given_up 2, step_without_peer 9" ("" when exact).
std::string DeviationText(const nlohmann::json& deviations) {
  std::string text;
  for (const auto& [kind, n] : deviations.items()) {
    text += (text.empty() ? "" : ", ") + kind + " " + std::to_string(n.get<int>());
  }
  return text;
}

std::string Markdown(const std::vector<CellResult>& results) {
  std::ostringstream out;
  out << "| cell | seed | completed | steps lost | f | f fault-free | same digest | exact | "
         "deviations | stalls | crashes | tau (fault-free) | wall s | note |\n"
      << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  char buf[512];
  for (const CellResult& r : results) {
    std::snprintf(buf, sizeof buf,
                  "| %s | %lld | %s | %lld | %.4f | %.4f | %s | %s | %s | %d | %d | %lld (%lld) | "
                  "%.1f | %s |\n",
                  r.cell.c_str(), r.seed,
                  r.completed ? "yes" : (r.timed_out ? "NO (deadline)" : "NO"), r.steps_lost, r.f,
                  r.f_ref, r.digest_match ? "yes" : "no", r.exact ? "yes" : "no",
                  DeviationText(r.deviations).c_str(), r.stalls, r.crashes, r.tau_final,
                  r.tau_ref, r.wall_s, r.note.c_str());
    out << buf;
  }
  return out.str();
}

}  // namespace

int RunCampaign(int argc, char** argv) {
  CampaignOptions o;
  o.world.world.forest.height = o.world.world.forest.width = 20;
  po::options_description desc("campaign options");
  AddWorldOptions(desc, o.world);
  // clang-format off
  desc.add_options()
      ("seeds", po::value(&o.seeds)->default_value(o.seeds), "comma-separated seeds")
      ("cells", po::value(&o.cells)->default_value(o.cells),
       "comma-separated cells: none loss5 loss20 loss40 delay50 delay200 dup10 server_restart "
       "station_down agent_kill stall_server stall_station stall_agent (SIGSTOP, SIGCONT 0.5, 2 or "
       "5 s later, at a seeded moment) cap64 partition netloss20 (the last three on lab hosts)")
      ("deadline", po::value(&o.deadline_s)->default_value(o.deadline_s),
       "seconds a cell may take before all of its processes are killed")
      ("work-dir", po::value(&o.work_dir)->default_value(o.work_dir),
       "logs and JSON of every cell")
      ("domain", po::value(&o.domain)->default_value(o.domain), "DDS domain id of the cells")
      ("quiet", po::bool_switch(&o.quiet), "no per-cell progress lines on stderr")
      ("lab", po::bool_switch(&o.lab),
       "run every cell with each process on its own virtual host (deploy/faultlab/lab.sh)")
      ("discovery-server", po::bool_switch(&o.discovery_server),
       "lab cells discover through a Discovery Server (fastdds discovery) on fire_server's host "
       "(cap64 always does)")
      ("tau-period", po::value(&o.tau_period_ms)->default_value(0),
       "paced cells: one agent step every MS milliseconds of wall clock (0 = lock-step)")
      ("radio", po::value(&o.radio)->default_value(o.radio),
       "relay (fire_server relays the beacons), direct (agents broadcast them) or fused "
       "(no beacons: fire_server sends each agent its image and the radio frame in one sample; "
       "the radio is then as reliable as the image)")
      ("markdown", po::value(&o.markdown), "also write the table as Markdown to FILE");
  // clang-format on
  po::variables_map vm;
  if (!ParseCommandLine(argc, argv, desc,
                        "usage: firefleet campaign [options]\n"
                        "The fault matrix: every cell x every seed as separate processes in a "
                        "private network namespace each (needs root).",
                        vm)) {
    return 0;
  }
  if (!vm.count("forest") || vm["forest"].defaulted()) {
    o.world.world.forest.height = o.world.world.forest.width = 20;
  }
  if (!vm.count("fires") || vm["fires"].defaulted()) o.world.world.fires = 2;
  FinishWorldOptions(o.world);
  // The model file the agents would read: sim's one-line error before any cell starts.
  if (o.world.world.agents > 0) core::MakeOnboardPolicy(o.world.policy, o.world.model);
  FIREFLEET_THROW_UNLESS(o.deadline_s >= 10, "--deadline must be >= 10 s, got ", o.deadline_s);
  FIREFLEET_THROW_UNLESS(o.tau_period_ms >= 0, "--tau-period must be >= 0, got ", o.tau_period_ms);
  dds::ParseRadio(o.radio);  // one error line for a bad name
  FIREFLEET_THROW_UNLESS(o.world.world.agents <= 200,
                         "campaign: at most 200 agents (one lab host each), got ",
                         o.world.world.agents);
  FIREFLEET_THROW_UNLESS(o.world.policy == "heuristic",
                         "campaign runs the heuristic policy only, got --policy ", o.world.policy);
  std::vector<Cell> cells;
  for (const std::string& name : Split(o.cells)) {
    bool found = false;
    for (const Cell& c : AllCells()) {
      if (c.name == name) {
        cells.push_back(c);
        found = true;
      }
    }
    FIREFLEET_THROW_UNLESS(found, "unknown campaign cell '", name, "'");
  }
  std::vector<long long> seeds;
  for (const std::string& s : Split(o.seeds)) seeds.push_back(std::stoll(s));
  FIREFLEET_THROW_UNLESS(!seeds.empty() && !cells.empty(), "no seeds or no cells");

  std::vector<CellResult> results;
  nlohmann::json rows = nlohmann::json::array();
  for (long long seed : seeds) {
    for (const Cell& cell : cells) {
      if (!o.quiet) std::fprintf(stderr, "campaign: seed %lld cell %s ...\n", seed, cell.name.c_str());
      const CellResult r = RunCell(o, cell, seed);
      if (!o.quiet) std::fprintf(stderr,
                   "campaign: seed %lld cell %-14s completed %s  steps lost %lld  f %.4f (fault-free "
                   "%.4f)  digest %s  exact %s%s%s  stalls %d  crashes %d  %.1f s\n",
                   seed, cell.name.c_str(), r.completed ? "yes" : "NO", r.steps_lost, r.f, r.f_ref,
                   r.digest_match ? "same" : "differs", r.exact ? "yes" : "no",
                   r.exact ? "" : " ", DeviationText(r.deviations).c_str(), r.stalls, r.crashes,
                   r.wall_s);
      results.push_back(r);
      rows.push_back(ToJson(r));
    }
  }
  const std::string table = Markdown(results);
  std::printf("%s", table.c_str());
  if (!o.markdown.empty()) std::ofstream(o.markdown) << table;
  WriteJson({{"cells", rows}, {"config", WorldToJson(o.world)}}, o.world.json);
  return 0;
}

}  // namespace firefleet::tools
