// The process-supervision module (runtime/process): spawn, reap, stop, and the exit policies of
// `firefleet launch` on small shell children.
#include "runtime/process/supervisor.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>

#include "runtime/core/check.h"

namespace firefleet::process {
namespace {

std::string TempLog(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("firefleet-supervisor-" + name + "-" + std::to_string(getpid()) + ".log"))
      .string();
}

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Polls until `done()` or `ms` pass.
// `stop` (optional) becomes true when any Poll asked to end the run.
template <typename Done>
bool PollUntil(Supervisor& s, Done done, int ms, bool* stop = nullptr) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  while (std::chrono::steady_clock::now() < deadline) {
    const bool asked = s.Poll();
    if (stop != nullptr && asked) *stop = true;
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST(ChildProcess, ReportsExitCodesAndSignalsAndWritesItsLog) {
  const std::string log = TempLog("codes");
  ChildProcess p({"/bin/sh", "-c", "echo hello; exit 3"}, {.log = log});
  ASSERT_TRUE(p.Wait(5000));
  EXPECT_EQ(p.ExitCode(), 3);
  EXPECT_TRUE(p.Failed());
  EXPECT_EQ(p.Describe(), "exit status 3");
  EXPECT_EQ(Read(log), "hello\n");
  ChildProcess q({"/bin/sh", "-c", "kill -9 $$"});
  ASSERT_TRUE(q.Wait(5000));
  EXPECT_EQ(q.TermSignal(), SIGKILL);
  EXPECT_TRUE(q.Failed());
  std::filesystem::remove(log);
}

TEST(ChildProcess, StopEndsAChildThatIgnoresSigterm) {
  ChildProcess p({"/bin/sh", "-c", "trap '' TERM; while true; do sleep 0.05; done"});
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto t0 = std::chrono::steady_clock::now();
  p.Stop(300);
  EXPECT_TRUE(p.exited());
  EXPECT_EQ(p.TermSignal(), SIGKILL);
  EXPECT_FALSE(p.Failed()) << "an exit we caused is not a failure";
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(3));
}

TEST(ChildProcess, AnExecFailureIsExitStatus127) {
  ChildProcess p({"/nonexistent/binary"});
  ASSERT_TRUE(p.Wait(5000));
  EXPECT_EQ(p.ExitCode(), 127);
}

TEST(Supervisor, RespawnsAFailingChildWithBackoffAndRecordsIt) {
  const std::string log = TempLog("respawn");
  const std::string marker = log + ".runs";
  std::filesystem::remove(marker);
  Supervisor s({.backoff_initial_s = 0.05, .backoff_max_s = 0.2, .max_respawns = 10});
  // Fails twice (signal, then exit 2), then finishes with 0.
  const int i = s.Start({"uav_agent", 3,
                         {"/bin/sh", "-c",
                          "echo run >> " + marker + "; n=$(wc -l < " + marker +
                              "); [ $n -eq 1 ] && kill -9 $$; [ $n -eq 2 ] && exit 2; exit 0"},
                         {.log = log},
                         ExitPolicy::kRespawn});
  ASSERT_TRUE(PollUntil(s, [&] { return s.respawns().size() == 2 && !s.Alive(i); }, 10000));
  ASSERT_EQ(s.exits().size(), 2u);
  EXPECT_EQ(s.exits()[0].role, "uav_agent");
  EXPECT_EQ(s.exits()[0].id, 3);
  EXPECT_EQ(s.exits()[0].signal, SIGKILL);
  EXPECT_EQ(s.exits()[0].action, "respawn");
  EXPECT_EQ(s.exits()[1].code, 2);
  EXPECT_EQ(s.respawns()[1].attempt, 2);
  EXPECT_GE(s.respawns()[1].wall_s - s.exits()[1].wall_s, 0.09) << "second backoff doubles";
  EXPECT_TRUE(s.process(i).ExitedOk());
  std::filesystem::remove(log);
  std::filesystem::remove(marker);
}

TEST(Supervisor, ContinueLeavesTheChildOutAndStopAsksToEndTheRun) {
  Supervisor s;
  const int a = s.Start({"base_station", -1, {"/bin/sh", "-c", "exit 1"}, {}, ExitPolicy::kContinue});
  ASSERT_TRUE(PollUntil(s, [&] { return !s.Alive(a); }, 5000));
  EXPECT_EQ(s.exits().at(0).action, "continue");
  EXPECT_TRUE(s.respawns().empty());
  EXPECT_FALSE(s.Poll()) << "a continue child does not end the run";
  s.Start({"fire_server", -1, {"/bin/sh", "-c", "exit 4"}, {}, ExitPolicy::kStop});
  bool stop = false;
  ASSERT_TRUE(PollUntil(s, [&] { return s.exits().size() == 2; }, 5000, &stop));
  EXPECT_TRUE(stop) << "Poll says the run ends";
  EXPECT_EQ(s.exits().at(1).action, "stop");
}

// A failed child that something else reaped first (SampleMemory, RunningCount: each asks
// whether it still runs) is still a failure Poll handles. Before, launch's memory sample lost
// such exits, so a fleet whose every agent failed at start waited forever.
TEST(Supervisor, AFailureReapedOutsidePollIsStillHandled) {
  Supervisor s({.backoff_initial_s = 0.0, .backoff_max_s = 0.0, .max_respawns = 0});
  const int i = s.Start({"uav_agent", 1, {"/bin/sh", "-c", "exit 3"}, {}, ExitPolicy::kRespawn});
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (s.RunningCount() > 0 && std::chrono::steady_clock::now() < deadline) {
    s.SampleMemory();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_FALSE(s.Running(i));
  s.Poll();
  ASSERT_EQ(s.exits().size(), 1u);
  EXPECT_EQ(s.exits()[0].code, 3);
  EXPECT_EQ(s.exits()[0].action, "give_up");
  s.Poll();
  EXPECT_EQ(s.exits().size(), 1u) << "handled once";
}

TEST(Supervisor, GivesUpAfterMaxRespawns) {
  Supervisor s({.backoff_initial_s = 0.0, .backoff_max_s = 0.0, .max_respawns = 2});
  const int i = s.Start({"uav_agent", 0, {"/bin/sh", "-c", "exit 9"}, {}, ExitPolicy::kRespawn});
  ASSERT_TRUE(PollUntil(s, [&] { return !s.Alive(i) && s.exits().size() == 3; }, 20000))
      << s.exits().size() << " exits";
  EXPECT_EQ(s.respawns().size(), 2u);
  EXPECT_EQ(s.exits().back().action, "give_up");
}

TEST(Supervisor, AChildThatKeepsFailingAtStartIsGivenUpSoon) {
  Supervisor s({.backoff_initial_s = 0.01, .backoff_max_s = 0.01, .max_respawns = 50});
  const int i = s.Start({"fire_server", -1, {"/bin/sh", "-c", "echo bad option >&2; exit 1"}, {},
                         ExitPolicy::kRespawn});
  ASSERT_TRUE(PollUntil(s, [&] { return !s.Alive(i); }, 5000));
  EXPECT_EQ(s.exits().size(), 3u) << "given up after three quick failures, not fifty";
  EXPECT_EQ(s.exits().back().action, "give_up");
}

TEST(Supervisor, AFinishedChildIsNotRespawned) {
  Supervisor s;
  const int i = s.Start({"uav_agent", 1, {"/bin/true"}, {}, ExitPolicy::kRespawn});
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  s.Poll();
  EXPECT_FALSE(s.Alive(i));
  EXPECT_TRUE(s.exits().empty());
  EXPECT_TRUE(s.respawns().empty());
}

// The campaign kills a child on purpose and starts it again later: the kill is no failure, the
// restart appends to the log and is no respawn, and a failure of the new process is seen.
TEST(Supervisor, AKilledChildRestartsWithItsCommandLineAndAppendsToItsLog) {
  const std::string log = TempLog("restart");
  Supervisor s;
  const int i = s.Start({"fire_server", -1, {"/bin/sh", "-c", "echo started; sleep 30"},
                         {.log = log}, ExitPolicy::kContinue});
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  s.process(i).Kill();
  s.Poll();
  EXPECT_TRUE(s.exits().empty()) << "a kill of ours is no failure";
  s.Restart(i);
  EXPECT_TRUE(s.Running(i));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  s.process(i).Signal(SIGKILL);
  ASSERT_TRUE(PollUntil(s, [&] { return !s.exits().empty(); }, 5000));
  EXPECT_EQ(s.exits()[0].signal, SIGKILL);
  EXPECT_TRUE(s.respawns().empty());
  std::ifstream in(log);
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  EXPECT_EQ(text, "started\nstarted\n");
  std::filesystem::remove(log);
}

TEST(Supervisor, UnknownPoliciesAreErrors) {
  EXPECT_EQ(ParseExitPolicy("respawn"), ExitPolicy::kRespawn);
  EXPECT_THROW(ParseExitPolicy("restart"), Error);
}

}  // namespace
}  // namespace firefleet::process
