// The Fast DDS fault transport (runtime/dds/fault_transport.h): a writer process with a fault
// spec and a reader process without one, over the default shared-memory profile on a private
// domain. Intra-process delivery would bypass every transport, hence the fork; and a process that
// used Fast DDS cannot fork a working child, so ctest runs each test in its own process.
#include <poll.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <set>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "runtime/core/check.h"
#include "runtime/dds/fault_transport.h"
#include "runtime/dds/topics.h"

namespace firefleet::dds {
namespace {

using Clock = std::chrono::steady_clock;

std::int64_t NowUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(Clock::now().time_since_epoch())
      .count();
}

// What the reader saw.
struct Seen {
  int samples = 0;      // distinct samples taken
  double min_ms = 1e9;  // smallest send-to-take latency
  double max_ms = 0;
};

// What the writer process reported (through a pipe).
struct WriterReport {
  FaultCounters counters;
  bool matched = false;
};

constexpr int kSamples = 200;

// Forks a writer that publishes kSamples beacons (best effort, one every 5 ms, the steady-clock
// send time in `tau`) with `faults`, reads them here, and returns what both sides saw.
Seen RunPair(int domain, const std::string& faults, WriterReport* report) {
  int fds[2];
  int go[2];  // the reader tells the writer it matched, so no sample goes to an unknown reader
  FIREFLEET_THROW_UNLESS(pipe(fds) == 0 && pipe(go) == 0, "pipe failed");
  const pid_t child = fork();
  if (child == 0) {
    close(fds[0]);
    close(go[1]);
    WriterReport r;
    {
      ParticipantOptions o;
      o.domain_id = domain;
      o.faults = faults;
      o.name = "fault_writer";
      Participant p(o);
      Writer<msg::Beacon> w(p, kBeaconTopic, TopicQos{false, false, 64});
      const auto deadline = Clock::now() + std::chrono::seconds(10);
      while (w.matched() < 1 && Clock::now() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      pollfd wait_go{go[0], POLLIN, 0};
      char byte = 0;
      r.matched = w.matched() >= 1 && poll(&wait_go, 1, 10000) == 1 && read(go[0], &byte, 1) == 1;
      for (int i = 0; i < kSamples && r.matched; ++i) {
        msg::Beacon b;
        b.agent_id(1);
        b.episode(static_cast<std::uint32_t>(i));
        b.tau(NowUs());
        w.Write(b);
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(800));  // let held messages go
      if (p.faults()) r.counters = p.faults()->counters();
    }
    (void)!write(fds[1], &r, sizeof r);
    _exit(0);
  }
  close(fds[1]);
  close(go[0]);
  Seen seen;
  {
    ParticipantOptions o;
    o.domain_id = domain;
    o.name = "fault_reader";
    Participant p(o);
    Reader<msg::Beacon> reader(p, kBeaconTopic, TopicQos{false, false, 64});
    std::set<std::uint32_t> ids;
    const auto deadline = Clock::now() + std::chrono::seconds(20);
    int status = 0;
    bool exited = false;
    bool told = false;
    while (Clock::now() < deadline) {
      if (!told && reader.matched() >= 1) {
        told = true;
        (void)!write(go[1], "g", 1);
      }
      msg::Beacon b;
      while (reader.Take(b)) {
        const double ms = (NowUs() - b.tau()) / 1000.0;
        if (ids.insert(b.episode()).second) {
          seen.min_ms = std::min(seen.min_ms, ms);
          seen.max_ms = std::max(seen.max_ms, ms);
        }
      }
      if (exited) break;  // one more drain after the writer is gone
      exited = waitpid(child, &status, WNOHANG) == child;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    if (!exited) {
      kill(child, SIGKILL);
      waitpid(child, &status, 0);
    }
    seen.samples = static_cast<int>(ids.size());
  }
  close(go[1]);
  const ssize_t n = read(fds[0], report, sizeof *report);
  close(fds[0]);
  if (n != static_cast<ssize_t>(sizeof *report)) *report = WriterReport{};
  return seen;
}

int Domain(int offset) { return 180 + (static_cast<int>(getpid()) + offset) % 40; }

TEST(FaultSpec, ParsesEveryKeyAndRejectsBadValues) {
  const FaultSpec s = ParseFaultSpec("delay=50,jitter=20,loss=5,dup=2.5,seed=9");
  EXPECT_EQ(s.delay_ms, 50);
  EXPECT_EQ(s.jitter_ms, 20);
  EXPECT_DOUBLE_EQ(s.loss, 0.05);
  EXPECT_DOUBLE_EQ(s.duplicate, 0.025);
  EXPECT_EQ(s.seed, 9u);
  EXPECT_TRUE(ParseFaultSpec("").Empty());
  EXPECT_THROW(ParseFaultSpec("loss=120"), Error);
  EXPECT_THROW(ParseFaultSpec("delay=-1"), Error);
  EXPECT_THROW(ParseFaultSpec("delay=5ms"), Error);
  EXPECT_THROW(ParseFaultSpec("latency=5"), Error);
  EXPECT_THROW(ParseFaultSpec("loss"), Error);
}

TEST(FaultTransport, WithoutFaultsEverySampleArrivesQuickly) {
  WriterReport r;
  const Seen seen = RunPair(Domain(0), "", &r);
  ASSERT_TRUE(r.matched);
  EXPECT_EQ(seen.samples, kSamples);
  EXPECT_LT(seen.min_ms, 50.0);  // (max is left to the machine's load)
}

TEST(FaultTransport, DelayHoldsEveryMessage) {
  WriterReport r;
  const Seen seen = RunPair(Domain(1), "delay=150", &r);
  ASSERT_TRUE(r.matched);
  EXPECT_EQ(seen.samples, kSamples);  // late, but in order and all there
  EXPECT_GE(seen.min_ms, 149.0);
  EXPECT_LT(seen.max_ms, 150.0 + 2000.0);  // held, not lost (generous: loaded CI machines)
  EXPECT_GE(r.counters.delayed, static_cast<std::uint64_t>(kSamples));
}

TEST(FaultTransport, JitterSpreadsTheDelay) {
  WriterReport r;
  const Seen seen = RunPair(Domain(4), "delay=50,jitter=150", &r);
  ASSERT_TRUE(r.matched);
  // Reordered messages: a best-effort reader drops a sample older than one it already has.
  EXPECT_GT(seen.samples, 0);
  EXPECT_LT(seen.samples, kSamples);
  EXPECT_GE(seen.min_ms, 49.0);
  // Delays are spread over [50, 200] ms, but the samples that survive are biased towards the
  // short ones (a long-delayed sample is usually overtaken and dropped), so only ask for a
  // clear spread rather than a long tail.
  EXPECT_GT(seen.max_ms - seen.min_ms, 20.0);
}

TEST(FaultTransport, LossDropsAboutThatFraction) {
  WriterReport r;
  const Seen seen = RunPair(Domain(2), "loss=50,seed=3", &r);
  ASSERT_TRUE(r.matched);
  EXPECT_GT(seen.samples, kSamples / 4);
  EXPECT_LT(seen.samples, kSamples * 3 / 4);
  EXPECT_GT(r.counters.dropped, static_cast<std::uint64_t>(kSamples / 4));
}

TEST(FaultTransport, DuplicatesAreSentTwiceAndDeliveredOnce) {
  WriterReport r;
  const Seen seen = RunPair(Domain(3), "dup=100", &r);
  ASSERT_TRUE(r.matched);
  EXPECT_EQ(seen.samples, kSamples);  // the RTPS reader drops the repeated sequence numbers
  EXPECT_GE(r.counters.duplicated, static_cast<std::uint64_t>(kSamples));
  EXPECT_EQ(r.counters.sent, 2 * (r.counters.sent - r.counters.duplicated));
}

}  // namespace
}  // namespace firefleet::dds
