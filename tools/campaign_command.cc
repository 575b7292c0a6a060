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
#include <sched.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/core/check.h"
#include "runtime/core/checkpoint.h"
#include "runtime/core/policy.h"
#include "runtime/core/simulator.h"
#include "tools/commands.h"
#include "tools/world_options.h"

namespace firefleet::tools {

namespace {

namespace fs = std::filesystem;
namespace po = boost::program_options;
using Clock = std::chrono::steady_clock;

// One column of the matrix.
struct Cell {
  std::string name;
  std::string faults;   // FIREFLEET_FAULTS for every process ("" = none)
  int capacity = -1;    // overrides --capacity when >= 0
  bool server_restart = false;
  bool station_down = false;
  bool agent_kill = false;
};

const std::vector<Cell>& AllCells() {
  static const std::vector<Cell> cells = {
      {"none", "", -1, false, false, false},
      {"loss5", "loss=5", -1, false, false, false},
      {"loss20", "loss=20", -1, false, false, false},
      {"loss40", "loss=40", -1, false, false, false},
      {"delay50", "delay=50", -1, false, false, false},
      {"delay200", "delay=200", -1, false, false, false},
      {"dup10", "dup=10", -1, false, false, false},
      {"server_restart", "", -1, true, false, false},
      {"station_down", "", 10, false, true, false},
      {"agent_kill", "", -1, false, false, true},
  };
  return cells;
}

struct CampaignOptions {
  CommonOptions world;
  std::string seeds = "1,2,3";
  std::string cells = "none,loss5,loss20,loss40,delay50,delay200,dup10,server_restart,"
                      "station_down,agent_kill";
  int deadline_s = 240;
  std::string markdown;
  std::string work_dir = "/tmp/firefleet-campaign";
  int domain = 90;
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
  int crashes = 0;
  long long tau_final = 0;
  long long tau_ref = 0;
  double wall_s = 0;
  std::string note;
};

nlohmann::json ToJson(const CellResult& r) {
  return {{"cell", r.cell},         {"seed", r.seed},           {"completed", r.completed},
          {"timed_out", r.timed_out}, {"steps_lost", r.steps_lost}, {"f", r.f},
          {"f_ref", r.f_ref},       {"digest_match", r.digest_match}, {"stalls", r.stalls},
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

std::string SelfDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  FIREFLEET_THROW_UNLESS(!ec, "cannot find the firefleet executable's directory");
  return exe.parent_path().string();
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int CountOf(const std::string& text, const std::string& needle) {
  int n = 0;
  for (std::size_t p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) {
    ++n;
  }
  return n;
}

// A process of one cell, started by fork/exec with its output in `log`.
struct Proc {
  std::string name;
  std::vector<std::string> argv;
  std::string log;
  pid_t pid = -1;
  bool running = false;
  bool killed_by_us = false;
  int status = 0;

  void Start() {
    std::vector<char*> args;
    for (std::string& a : argv) args.push_back(a.data());
    args.push_back(nullptr);
    pid = fork();
    if (pid == 0) {
      FILE* f = std::fopen(log.c_str(), "a");
      if (f != nullptr) {
        dup2(fileno(f), STDOUT_FILENO);
        dup2(fileno(f), STDERR_FILENO);
      }
      execv(args[0], args.data());
      _exit(127);
    }
    running = pid > 0;
    killed_by_us = false;
  }
  void Poll() {
    if (running && waitpid(pid, &status, WNOHANG) == pid) running = false;
  }
  void Kill() {
    if (!running) return;
    killed_by_us = true;
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    running = false;
  }
  // Exited on its own with a signal or a failure status.
  bool Crashed() const {
    if (running || killed_by_us || pid <= 0) return false;
    return WIFSIGNALED(status) || (WIFEXITED(status) && WEXITSTATUS(status) != 0);
  }
};

int CheckpointT(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return -1;
  try {
    return core::LoadCheckpointFile(path).t;
  } catch (const std::exception&) {
    return -1;
  }
}

// Runs one cell in the current (already private) namespace; writes the result JSON to `out`.
CellResult RunCellHere(const CampaignOptions& o, const Cell& cell, long long seed,
                       const std::string& dir) {
  CellResult r;
  r.cell = cell.name;
  r.seed = seed;
  core::WorldConfig config = o.world.world;
  if (cell.capacity >= 0) config.capacity = cell.capacity;
  core::HeuristicPolicy policy;
  const core::EpisodeResult ref = core::RunEpisode(config, static_cast<std::uint64_t>(seed), &policy);
  r.f_ref = ref.f;
  r.tau_ref = ref.tau_final;

  const std::string bin = SelfDir();
  const std::string profile =
      std::string(FIREFLEET_SOURCE_ROOT) + "/deploy/faultlab/firefleet_faults.xml";
  setenv("FIREFLEET_DDS_PROFILE", profile.c_str(), 1);
  if (cell.faults.empty()) {
    unsetenv("FIREFLEET_FAULTS");
  } else {
    setenv("FIREFLEET_FAULTS", (cell.faults + ",seed=" + std::to_string(seed)).c_str(), 1);
  }
  const std::string domain = std::to_string(o.domain);
  const std::string agents = std::to_string(config.agents);
  const std::string capacity = std::to_string(config.capacity);
  const std::string checkpoint = dir + "/world.ffwc";
  const std::string json = dir + "/server.json";
  Proc station{"base_station",
               {bin + "/base_station", "--domain", domain},
               dir + "/station.log"};
  Proc server{"fire_server",
              {bin + "/fire_server", "--forest", std::to_string(config.forest.width), "--fires",
               std::to_string(config.fires), "--agents", agents, "--capacity", capacity, "--seed",
               std::to_string(seed), "--domain", domain, "--command-timeout", "5000",
               "--agent-timeout", "10000", "--join-timeout", "60000", "--checkpoint", checkpoint,
               // The relay waits for a late beacon almost as long as the agents would.
               "--radio-wait", "850",
               "--json", json},
              dir + "/server.log"};
  std::vector<Proc> uavs;
  for (int k = 0; k < config.agents; ++k) {
    uavs.push_back({"uav_agent_" + std::to_string(k),
                    {bin + "/uav_agent", "--id", std::to_string(k), "--agents", agents,
                     "--capacity", capacity, "--domain", domain, "--beacon-wait", "1000",
                     "--peer-timeout", "12000", "--refill-wait", "1000"},
                    dir + "/agent" + std::to_string(k) + ".log"});
  }
  station.Start();
  for (Proc& a : uavs) a.Start();
  server.Start();

  const Clock::time_point start = Clock::now();
  const Clock::time_point deadline = start + std::chrono::seconds(o.deadline_s);
  bool fault_done = false;
  Clock::time_point restart_at{};
  Proc* to_restart = nullptr;
  const int fault_t = std::max(1, ref.t_final / 3);
  while (Clock::now() < deadline) {
    server.Poll();
    station.Poll();
    for (Proc& a : uavs) a.Poll();
    if (to_restart != nullptr && Clock::now() >= restart_at) {
      to_restart->argv[0] = to_restart->argv[0];  // same command line
      to_restart->Start();
      to_restart = nullptr;
    }
    if (!server.running && to_restart != &server) break;
    if (!fault_done && (cell.server_restart || cell.station_down || cell.agent_kill) &&
        CheckpointT(checkpoint) >= fault_t) {
      fault_done = true;
      if (cell.server_restart) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));  // between two updates
        server.Kill();
        to_restart = &server;
        restart_at = Clock::now() + std::chrono::seconds(2);
      } else if (cell.station_down) {
        station.Kill();
        to_restart = &station;
        restart_at = Clock::now() + std::chrono::seconds(5);
      } else {
        uavs[uavs.size() / 2].Kill();
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  r.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  r.timed_out = server.running;
  server.Kill();
  // Agents leave on the result; give them a moment, then stop whatever is left.
  const Clock::time_point grace = Clock::now() + std::chrono::seconds(10);
  for (Proc& a : uavs) {
    while (a.running && Clock::now() < grace) {
      a.Poll();
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    a.Kill();
  }
  station.Kill();
  r.crashes = server.Crashed() + station.Crashed();
  for (const Proc& a : uavs) r.crashes += a.Crashed();
  const std::string server_log = ReadText(dir + "/server.log");
  r.stalls = CountOf(server_log, "no longer waited for");
  if (fault_done && (cell.server_restart || cell.station_down || cell.agent_kill)) {
    r.note = cell.server_restart ? "server killed at t " + std::to_string(fault_t)
             : cell.station_down ? "station down 5 s from t " + std::to_string(fault_t)
                                 : "agent killed at t " + std::to_string(fault_t);
  }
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
  return r;
}

// Forks a child that enters a private network + mount namespace (own /dev/shm, loopback up)
// and runs the cell there; kills its whole process group at the deadline.
CellResult RunCell(const CampaignOptions& o, const Cell& cell, long long seed) {
  const std::string dir = o.work_dir + "/" + cell.name + "-seed" + std::to_string(seed);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string result_file = dir + "/cell.json";
  const pid_t child = fork();
  FIREFLEET_THROW_UNLESS(child >= 0, "fork failed");
  if (child == 0) {
    setpgid(0, 0);
    int status = 1;
    try {
      FIREFLEET_THROW_UNLESS(unshare(CLONE_NEWNET | CLONE_NEWNS) == 0,
                             "campaign: unshare(network, mount) failed: run as root");
      mount("none", "/", nullptr, MS_REC | MS_PRIVATE, nullptr);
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
    r.crashes = j.at("crashes");
    r.tau_final = j.at("tau_final");
    r.tau_ref = j.at("tau_ref");
    r.wall_s = j.at("wall_s");
    r.note = j.at("note");
  } catch (const std::exception&) {
    r.timed_out = !exited;
    r.note = exited ? "cell failed (see " + dir + ")" : "cell killed at the hard deadline";
  }
  return r;
}

std::string Markdown(const std::vector<CellResult>& results) {
  std::ostringstream out;
  out << "| cell | seed | completed | steps lost | f | f fault-free | same digest | stalls | "
         "crashes | tau (fault-free) | wall s | note |\n"
      << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  char buf[512];
  for (const CellResult& r : results) {
    std::snprintf(buf, sizeof buf,
                  "| %s | %lld | %s | %lld | %.4f | %.4f | %s | %d | %d | %lld (%lld) | %.1f | %s |\n",
                  r.cell.c_str(), r.seed,
                  r.completed ? "yes" : (r.timed_out ? "NO (deadline)" : "NO"), r.steps_lost, r.f,
                  r.f_ref, r.digest_match ? "yes" : "no", r.stalls, r.crashes, r.tau_final,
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
       "station_down agent_kill")
      ("deadline", po::value(&o.deadline_s)->default_value(o.deadline_s),
       "seconds a cell may take before all of its processes are killed")
      ("work-dir", po::value(&o.work_dir)->default_value(o.work_dir),
       "logs and JSON of every cell")
      ("domain", po::value(&o.domain)->default_value(o.domain), "DDS domain id of the cells")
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
  FIREFLEET_THROW_UNLESS(o.deadline_s >= 10, "--deadline must be >= 10 s, got ", o.deadline_s);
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
      std::fprintf(stderr, "campaign: seed %lld cell %s ...\n", seed, cell.name.c_str());
      const CellResult r = RunCell(o, cell, seed);
      std::fprintf(stderr,
                   "campaign: seed %lld cell %-14s completed %s  steps lost %lld  f %.4f (fault-free "
                   "%.4f)  digest %s  stalls %d  crashes %d  %.1f s\n",
                   seed, cell.name.c_str(), r.completed ? "yes" : "NO", r.steps_lost, r.f, r.f_ref,
                   r.digest_match ? "same" : "differs", r.stalls, r.crashes, r.wall_s);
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
