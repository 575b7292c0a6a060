// The participant wrapper in one process: DDS partitions (one per agent's camera, a wildcard for
// monitors) and batched wake-ups (ReaderBase::NotifyAfter). Runs inside a private network
// namespace (in_netns.sh) with the default shared-memory profile.
#include <gtest/gtest.h>

#include <chrono>
#include <set>
#include <thread>

#include "runtime/dds/topics.h"

namespace firefleet::dds {
namespace {

using std::chrono::milliseconds;

ParticipantOptions OnDomain(int domain, const char* name) {
  ParticipantOptions o;
  o.domain_id = domain;
  o.name = name;
  return o;
}

// Polls until `reader` matched `n` writers or 10 s pass.
template <typename R>
bool WaitMatched(Participant& p, const R& reader, int n) {
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  while (reader.matched() < n && Clock::now() < deadline) {
    p.waker().WaitUntil(p.waker().generation(), Clock::now() + milliseconds(20));
  }
  return reader.matched() >= n;
}

msg::CameraImage Image(int k, std::int64_t tau) {
  msg::CameraImage m;
  m.agent_id(k);
  m.tau(tau);
  m.h(1);
  m.w(1);
  m.pixels().push_back(0);
  return m;
}

// Takes images for `ms` and returns the agent ids seen.
std::set<std::uint32_t> Collect(Participant& p, Reader<msg::CameraImage>& r, int ms) {
  std::set<std::uint32_t> ids;
  const auto deadline = Clock::now() + milliseconds(ms);
  msg::CameraImage m;
  while (Clock::now() < deadline) {
    while (r.Take(m)) ids.insert(m.agent_id());
    p.waker().WaitUntil(p.waker().generation(), Clock::now() + milliseconds(10));
  }
  return ids;
}

TEST(Partitions, ACameraReaderHearsOnlyItsOwnPartition) {
  Participant server(OnDomain(211, "server"));
  Participant agent(OnDomain(211, "agent_1"));
  Writer<msg::CameraImage> w0(server, kCameraTopic, kCameraQos, CameraPartition(0));
  Writer<msg::CameraImage> w1(server, kCameraTopic, kCameraQos, CameraPartition(1));
  Writer<msg::CameraImage> w2(server, kCameraTopic, kCameraQos, CameraPartition(2));
  Reader<msg::CameraImage> r(agent, kCameraTopic, kCameraQos, CameraPartition(1));
  ASSERT_TRUE(WaitMatched(agent, r, 1));
  std::this_thread::sleep_for(milliseconds(300));  // would the other two match too?
  EXPECT_EQ(r.matched(), 1);
  for (int tau = 0; tau < 5; ++tau) {
    w0.Write(Image(0, tau));
    w1.Write(Image(1, tau));
    w2.Write(Image(2, tau));
  }
  EXPECT_EQ(Collect(agent, r, 300), (std::set<std::uint32_t>{1}));
}

TEST(Partitions, AWildcardReaderHearsEveryCamera) {
  Participant server(OnDomain(212, "server"));
  Participant monitor(OnDomain(212, "monitor"));
  Writer<msg::CameraImage> w0(server, kCameraTopic, kCameraQos, CameraPartition(0));
  Writer<msg::CameraImage> w7(server, kCameraTopic, kCameraQos, CameraPartition(7));
  // A writer in the default partition is not a camera of any agent.
  Writer<msg::CameraImage> stray(server, kCameraTopic, kCameraQos);
  Reader<msg::CameraImage> r(monitor, kCameraTopic, kCameraQos, kAllCamerasPartition);
  ASSERT_TRUE(WaitMatched(monitor, r, 2));
  std::this_thread::sleep_for(milliseconds(300));
  EXPECT_EQ(r.matched(), 2);
  w0.Write(Image(0, 0));
  w7.Write(Image(7, 0));
  stray.Write(Image(3, 0));
  EXPECT_EQ(Collect(monitor, r, 300), (std::set<std::uint32_t>{0, 7}));
}

// Counts how often the waker's generation moves while `n` samples arrive one by one.
struct WakeCount {
  int wakes_before_last = 0;  // generation changes seen before the n-th sample was written
  bool woke_after_last = false;
};

WakeCount CountWakes(int domain, int n, int notify_after) {
  Participant a(OnDomain(domain, "writer"));
  Participant b(OnDomain(domain, "reader"));
  Writer<msg::Beacon> w(a, kBeaconTopic, TopicQos{true, false, 64});
  Reader<msg::Beacon> r(b, kBeaconTopic, TopicQos{true, false, 64});
  EXPECT_TRUE(WaitMatched(b, r, 1));
  std::this_thread::sleep_for(milliseconds(200));  // let discovery traffic settle
  Waker& waker = b.waker();
  r.ResetArrivals();
  r.NotifyAfter(notify_after);
  WakeCount out;
  std::uint64_t seen = waker.generation();
  msg::Beacon m;
  for (int i = 0; i < n; ++i) {
    m.tau(i);
    w.Write(m);
    std::this_thread::sleep_for(milliseconds(30));  // delivered by now on shared memory
    const std::uint64_t g = waker.generation();
    if (i + 1 < n && g != seen) ++out.wakes_before_last;
    if (i + 1 == n) out.woke_after_last = g != seen;
    seen = g;
  }
  int taken = 0;
  while (r.Take(m)) ++taken;
  EXPECT_EQ(taken, n);  // batching delays the wake-up, it never loses a sample
  return out;
}

TEST(NotifyAfter, WakesOnceWhenTheNthSampleArrives) {
  const WakeCount batched = CountWakes(213, 5, 5);
  EXPECT_EQ(batched.wakes_before_last, 0);
  EXPECT_TRUE(batched.woke_after_last);
  // The default: every sample wakes the node (so the test above can fail).
  const WakeCount every = CountWakes(214, 5, 1);
  EXPECT_EQ(every.wakes_before_last, 4);
  EXPECT_TRUE(every.woke_after_last);
}

TEST(NotifyAfter, WakesAtOnceWhenTheSamplesAreAlreadyThere) {
  Participant a(OnDomain(215, "writer"));
  Participant b(OnDomain(215, "reader"));
  Writer<msg::Beacon> w(a, kBeaconTopic, TopicQos{true, false, 64});
  Reader<msg::Beacon> r(b, kBeaconTopic, TopicQos{true, false, 64});
  ASSERT_TRUE(WaitMatched(b, r, 1));
  std::this_thread::sleep_for(milliseconds(200));
  r.ResetArrivals();  // threshold "never" until NotifyAfter
  const std::uint64_t seen = b.waker().generation();
  msg::Beacon m;
  for (int i = 0; i < 3; ++i) w.Write(m);
  std::this_thread::sleep_for(milliseconds(100));
  EXPECT_EQ(b.waker().generation(), seen);  // arrived, but nobody asked to be woken
  r.NotifyAfter(3);                          // they are all here: wake now, do not wait
  EXPECT_NE(b.waker().generation(), seen);
}

}  // namespace
}  // namespace firefleet::dds
