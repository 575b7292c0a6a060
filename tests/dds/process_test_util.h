// Helpers for the multi-process DDS tests: start the real binaries by fork/exec, wait for them
// with a deadline, stop them by PID, read their logs and JSON.
#pragma once

#include <signal.h>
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

namespace firefleet::testing {

// Directory of the built executables (fire_server, uav_agent, base_station, firefleet).
inline std::string BinDir() { return FIREFLEET_TEST_BIN_DIR; }

// A fresh directory for one test's logs and JSON files.
inline std::string TestDir(const std::string& name) {
  const std::string dir = "/tmp/firefleet-ddstest-" + name + "-" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// One child process; killed (SIGKILL) by the destructor if still running.
class Process {
 public:
  Process(const std::vector<std::string>& argv, const std::string& log) : log_(log) {
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    pid_ = fork();
    if (pid_ == 0) {
      FILE* f = std::fopen(log.c_str(), "w");
      if (f != nullptr) {
        dup2(fileno(f), STDOUT_FILENO);
        dup2(fileno(f), STDERR_FILENO);
      }
      execv(args[0], args.data());
      _exit(127);
    }
  }
  ~Process() {
    if (running()) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status_, 0);
    }
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  bool running() {
    if (exited_) return false;
    if (waitpid(pid_, &status_, WNOHANG) == pid_) exited_ = true;
    return !exited_;
  }
  void Signal(int sig) { kill(pid_, sig); }
  // Waits up to `ms`; returns true when the process exited.
  bool Wait(int ms) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
    while (running()) {
      if (std::chrono::steady_clock::now() >= deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return true;
  }
  // Kills with SIGKILL and reaps.
  void Kill() {
    if (!running()) return;
    kill(pid_, SIGKILL);
    waitpid(pid_, &status_, 0);
    exited_ = true;
  }
  bool exited_ok() const { return exited_ && WIFEXITED(status_) && WEXITSTATUS(status_) == 0; }
  std::string log() const { return ReadFile(log_); }

 private:
  pid_t pid_ = -1;
  int status_ = 0;
  bool exited_ = false;
  std::string log_;
};

// Removes shared-memory segments left by killed processes.
inline void CleanSharedMemory() {
  if (std::system("fastdds shm clean >/dev/null 2>&1") != 0) {
    std::fprintf(stderr, "fastdds shm clean failed\n");
  }
}

}  // namespace firefleet::testing
