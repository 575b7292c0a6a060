#include "runtime/process/supervisor.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include <signal.h>

#include "runtime/core/check.h"

namespace firefleet::process {

ExitPolicy ParseExitPolicy(const std::string& name) {
  if (name == "respawn") return ExitPolicy::kRespawn;
  if (name == "continue") return ExitPolicy::kContinue;
  if (name == "stop") return ExitPolicy::kStop;
  throw Error("unknown exit policy '" + name + "' (expected respawn, continue or stop)");
}

const char* ExitPolicyName(ExitPolicy policy) {
  switch (policy) {
    case ExitPolicy::kRespawn: return "respawn";
    case ExitPolicy::kContinue: return "continue";
    case ExitPolicy::kStop: return "stop";
  }
  return "?";
}

namespace {
double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

Supervisor::Supervisor(Options options) : options_(options), start_s_(SteadySeconds()) {
  FIREFLEET_THROW_UNLESS(options.backoff_initial_s >= 0 && options.backoff_max_s >= 0 &&
                             options.max_respawns >= 0,
                         "supervisor: backoff and respawn limits must be >= 0");
}

Supervisor::~Supervisor() { StopAll(2000); }

double Supervisor::Now() const { return SteadySeconds() - start_s_; }

std::string Supervisor::Name(const ChildSpec& spec) {
  std::string name = spec.role;
  if (spec.id >= 0) {
    name += ' ';
    name += std::to_string(spec.id);
  }
  return name;
}

int Supervisor::Start(ChildSpec spec) {
  auto c = std::make_unique<Child>();
  c->process = ChildProcess(spec.argv, spec.spawn);
  c->started_s = Now();
  c->spec = std::move(spec);
  children_.push_back(std::move(c));
  return static_cast<int>(children_.size()) - 1;
}

void Supervisor::Restart(int index) {
  Child& c = *children_[index];
  SpawnOptions spawn = c.spec.spawn;
  spawn.append_log = true;
  c.process = ChildProcess(c.spec.argv, spawn);
  c.respawn_at.reset();
  c.handled = false;
  c.started_s = Now();
}

bool Supervisor::Poll() {
  bool stop = false;
  const double now = Now();
  for (auto& cp : children_) {
    Child& c = *cp;
    if (c.respawn_at) {
      if (stopping_ || now < *c.respawn_at) continue;
      c.respawn_at.reset();
      ++c.respawns;
      SpawnOptions spawn = c.spec.spawn;
      spawn.append_log = true;  // keep what the dead process said
      c.process = ChildProcess(c.spec.argv, spawn);
      c.handled = false;
      c.started_s = now;
      respawns_.push_back({c.spec.role, c.spec.id, c.process.pid(), now, c.respawns});
      std::fprintf(stderr, "%s: respawned %s (pid %d, attempt %d)\n", options_.label.c_str(),
                   Name(c.spec).c_str(), c.process.pid(), c.respawns);
      continue;
    }
    if (c.process.pid() <= 0 || c.handled) continue;
    if (c.process.Running()) continue;
    c.handled = true;
    if (!c.process.Failed()) continue;  // finished (exit 0) or stopped by us
    ExitRecord r;
    r.role = c.spec.role;
    r.id = c.spec.id;
    r.pid = c.process.pid();
    r.status = c.process.Describe();
    r.signal = c.process.TermSignal();
    r.code = c.process.ExitCode();
    r.wall_s = now;
    ExitPolicy policy = c.spec.on_exit;
    c.quick_failures = now - c.started_s < options_.quick_failure_s ? c.quick_failures + 1 : 0;
    if (policy == ExitPolicy::kRespawn && (c.respawns >= options_.max_respawns ||
                                           c.quick_failures >= options_.max_quick_failures)) {
      r.action = "give_up";
      c.given_up = true;
    } else {
      r.action = ExitPolicyName(policy);
    }
    if (stopping_) r.action = "stop";
    if (r.action == "respawn") {
      const double backoff = std::min(options_.backoff_max_s,
                                      options_.backoff_initial_s * std::pow(2.0, c.respawns));
      c.respawn_at = now + backoff;
    }
    if (r.action == "stop") stop = true;
    std::fprintf(stderr, "%s: %s (pid %d) failed with %s: %s\n", options_.label.c_str(),
                 Name(c.spec).c_str(), r.pid, r.status.c_str(),
                 r.action == "give_up"
                     ? (c.quick_failures >= options_.max_quick_failures
                            ? "it fails at start, not respawned again"
                            : "respawned too often, not respawned again")
                     : (r.action == "respawn" ? "respawning"
                                              : (r.action == "continue" ? "the rest continue"
                                                                        : "stopping the run")));
    exits_.push_back(r);
  }
  return stop;
}

bool Supervisor::Running(int index) { return children_[index]->process.Running(); }

bool Supervisor::Alive(int index) {
  return Running(index) || children_[index]->respawn_at.has_value();
}

int Supervisor::RunningCount() {
  int n = 0;
  for (int i = 0; i < size(); ++i) n += Running(i) ? 1 : 0;
  return n;
}

int Supervisor::Find(const std::string& role, int id) const {
  for (int i = 0; i < size(); ++i) {
    if (children_[i]->spec.role == role && children_[i]->spec.id == id) return i;
  }
  return -1;
}

void Supervisor::SampleMemory() {
  for (auto& c : children_) {
    if (c->process.Running()) c->max_rss_kb = std::max(c->max_rss_kb, ResidentKb(c->process.pid()));
  }
}

void Supervisor::WaitAll(int ms) {
  const double deadline = Now() + ms / 1000.0;
  while (RunningCount() > 0 && Now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void Supervisor::StopAll(int grace_ms) {
  stopping_ = true;
  for (auto& c : children_) {
    c->respawn_at.reset();
    c->process.Terminate();
  }
  WaitAll(grace_ms);
  for (auto& c : children_) c->process.Kill();
}

}  // namespace firefleet::process
