// A supervisor of named child processes with an exit policy per child, as ros2 launch's
// `respawn` and systemd's `Restart=on-failure` offer: a child that fails (a signal or a non-zero
// exit) is respawned with exponential backoff, left out (the rest continue), or ends the run.
// `firefleet launch` runs the fleet with it, the campaign each cell's processes. No DDS here; the caller polls from its own loop.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "runtime/process/child_process.h"

namespace firefleet::process {

enum class ExitPolicy {
  kRespawn,   // start it again (backoff), up to max_respawns times
  kContinue,  // the others go on without it
  kStop,      // the run ends
};
// "respawn" | "continue" | "stop"; throws firefleet::Error otherwise.
ExitPolicy ParseExitPolicy(const std::string& name);
const char* ExitPolicyName(ExitPolicy policy);

struct ChildSpec {
  std::string role{};               // "uav_agent", "base_station", "fire_server", ...
  int id = -1;                      // agent id, -1 for the others
  std::vector<std::string> argv{};  // argv[0] is a path
  SpawnOptions spawn{};
  ExitPolicy on_exit = ExitPolicy::kStop;
};

// A child's failure, and what the supervisor did about it.
struct ExitRecord {
  std::string role;
  int id = -1;
  int pid = -1;
  std::string status;     // "signal Killed", "exit status 1"
  int signal = 0;         // the signal it died of, else 0
  int code = -1;          // its exit code, else -1
  double wall_s = 0.0;    // seconds since the supervisor started
  std::string action;     // "respawn", "continue", "stop", "give_up" (respawned too often)
};

struct RespawnRecord {
  std::string role;
  int id = -1;
  int pid = -1;           // the new process
  double wall_s = 0.0;
  int attempt = 0;        // 1 for the first respawn of this child
};

class Supervisor {
 public:
  struct Options {
    double backoff_initial_s = 0.25;  // wait before the first respawn
    double backoff_max_s = 4.0;       // doubling up to this
    int max_respawns = 20;            // per child; then it is given up (left out)
    // A child that fails this many times in a row, each time within `quick_failure_s` of its
    // start, is given up at once (a bad option or file, not a crash worth retrying).
    int max_quick_failures = 3;
    double quick_failure_s = 2.0;
    std::string label = "launch";  // first word of its lines on stderr ("launch: ...")
  };
  explicit Supervisor(Options options);
  Supervisor() : Supervisor(Options{}) {}
  // Stops every child still running (SIGTERM, then SIGKILL after 2 s).
  ~Supervisor();

  // Starts a child; returns its index.
  int Start(ChildSpec spec);
  // Starts child `index` again with its command line, its output appended to its log: a
  // deliberate restart of a child its caller killed or that ended (not a respawn, not counted).
  void Restart(int index);
  // Reaps exited children and applies their policies; starts respawns that are due. Returns
  // true when a child with the kStop policy failed (the caller should end the run).
  bool Poll();

  int size() const { return static_cast<int>(children_.size()); }
  bool Running(int index);
  // Running, or failed and waiting for its respawn.
  bool Alive(int index);
  const ChildSpec& spec(int index) const { return children_[index]->spec; }
  ChildProcess& process(int index) { return children_[index]->process; }
  int RunningCount();
  // The first child with this role (and id), or -1.
  int Find(const std::string& role, int id = -1) const;

  const std::vector<ExitRecord>& exits() const { return exits_; }
  const std::vector<RespawnRecord>& respawns() const { return respawns_; }
  // Samples every running child's resident set; the largest seen per child.
  void SampleMemory();
  long max_rss_kb(int index) const { return children_[index]->max_rss_kb; }

  // Waits up to `ms` for every child to exit by itself (no respawns meanwhile).
  void WaitAll(int ms);
  // SIGTERM to every running child, SIGKILL after `grace_ms`; no more respawns.
  void StopAll(int grace_ms);

 private:
  struct Child {
    ChildSpec spec;
    ChildProcess process;
    int respawns = 0;
    int quick_failures = 0;            // in a row
    double started_s = 0.0;
    std::optional<double> respawn_at;  // seconds since start
    bool given_up = false;
    // Poll has seen this process's end. (Not ChildProcess::exited(): any Running() call, e.g.
    // SampleMemory's, reaps the process, and its failure must still be handled once.)
    bool handled = false;
    long max_rss_kb = 0;
  };
  double Now() const;
  // "uav_agent 3", "fire_server".
  static std::string Name(const ChildSpec& spec);

  Options options_;
  double start_s_;
  bool stopping_ = false;
  std::vector<std::unique_ptr<Child>> children_;
  std::vector<ExitRecord> exits_;
  std::vector<RespawnRecord> respawns_;
};

}  // namespace firefleet::process
