// The fault lab (deploy/faultlab/lab.sh) measured with plain UDP between its virtual hosts: the
// hosts reach each other only over the switch, link loss drops about that fraction without the
// sender ever seeing an error, a partition cuts exactly the group off until it is healed, and an
// HTB cap holds a link near its rate in both directions. Runs inside tests/dds/in_netns.sh (a
// private network and mount namespace); the lab's namespaces live under a private /run/netns,
// so they vanish with the test. Needs root (network namespaces); skips otherwise.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const std::string kLab = std::string(FIREFLEET_SOURCE_ROOT) + "/deploy/faultlab/lab.sh";
// lab.sh gives the i-th host (from 1) address 10.231.0.i.
const char* const kX = "10.231.0.1";
const char* const kZ = "10.231.0.3";

int Lab(const std::string& args) {
  return std::system((kLab + " " + args + " >/dev/null 2>&1").c_str());
}

// Moves the calling thread into lab host `name`'s network namespace.
bool EnterHost(const std::string& name) {
  const int fd = open(("/run/netns/ff-" + name).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = setns(fd, CLONE_NEWNET) == 0;
  close(fd);
  return ok;
}

// The probe's port on `address`.
sockaddr_in ProbeAddress(const char* address) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(47000);
  inet_pton(AF_INET, address, &a.sin_addr);
  return a;
}

struct Traffic {
  int sent = 0;         // sendto() calls that succeeded
  int send_errors = 0;  // sendto() calls that failed
  int received = 0;     // datagrams
  long long bytes = 0;  // payload bytes received
};

// Host `from` sends `count` datagrams of `size` bytes to `to_addr` on host `to`, one every
// `gap`; the receiver counts what arrives until `linger` after the last send.
Traffic Send(const std::string& from, const std::string& to, const char* to_addr, int count,
             int size, std::chrono::microseconds gap,
             std::chrono::milliseconds linger = std::chrono::milliseconds(300)) {
  Traffic t;
  std::atomic<bool> bound{false};
  std::atomic<bool> failed{false};
  std::atomic<bool> done_sending{false};
  Clock::time_point last_send{};
  std::thread receiver([&] {
    if (!EnterHost(to)) {
      failed = true;
      bound = true;
      return;
    }
    const int s = socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a = ProbeAddress(to_addr);
    const int rcvbuf = 4 << 20;
    setsockopt(s, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    timeval tv{0, 20000};
    setsockopt(s, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    if (bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) failed = true;
    bound = true;
    std::vector<char> buf(65536);
    while (!failed) {
      const ssize_t n = recv(s, buf.data(), buf.size(), 0);
      if (n > 0) {
        ++t.received;
        t.bytes += n;
      } else if (done_sending && Clock::now() > last_send + linger) {
        break;
      }
    }
    close(s);
  });
  while (!bound) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::thread sender([&] {
    if (failed || !EnterHost(from)) {
      failed = true;
      return;
    }
    const int s = socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a = ProbeAddress(to_addr);
    const std::vector<char> payload(size, 'x');
    Clock::time_point next = Clock::now();
    for (int i = 0; i < count; ++i) {
      std::this_thread::sleep_until(next);
      next += gap;
      // Never blocks: behind a cap the socket's send buffer fills (that counts as an error).
      if (sendto(s, payload.data(), payload.size(), MSG_DONTWAIT,
                 reinterpret_cast<sockaddr*>(&a), sizeof a) ==
          static_cast<ssize_t>(payload.size())) {
        ++t.sent;
      } else {
        ++t.send_errors;
      }
    }
    close(s);
  });
  sender.join();
  last_send = Clock::now();
  done_sending = true;
  receiver.join();
  EXPECT_FALSE(failed) << "could not enter a lab host or bind";
  return t;
}

class FaultLab : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (geteuid() != 0) {
      skip_ = "needs root (network namespaces)";
      return;
    }
    // A private /run/netns: in_netns.sh gave this process its own mount namespace.
    std::error_code ec;
    fs::create_directories("/run/netns", ec);
    if (mount("tmpfs", "/run/netns", "tmpfs", 0, "size=1m") != 0) {
      skip_ = "no private /run/netns (run under tests/dds/in_netns.sh)";
      return;
    }
    state_ = fs::temp_directory_path() / ("firefleet-lab-test-" + std::to_string(getpid()));
    setenv("FIREFLEET_LAB_STATE", state_.c_str(), 1);
    if (Lab("up x y z") != 0) skip_ = "lab.sh up failed (no veth/bridge support?)";
  }
  static void TearDownTestSuite() {
    if (!state_.empty()) {
      Lab("down");
      std::error_code ec;
      fs::remove_all(state_, ec);
    }
  }
  void SetUp() override {
    if (!skip_.empty()) GTEST_SKIP() << skip_;
    ASSERT_EQ(Lab("clear"), 0);
    ASSERT_EQ(Lab("heal"), 0);
  }

  static inline std::string skip_;
  static inline fs::path state_;
};

TEST_F(FaultLab, HostsReachEachOtherOverTheSwitch) {
  const Traffic t = Send("y", "x", kX, 500, 200, std::chrono::microseconds(200));
  EXPECT_EQ(t.send_errors, 0);
  EXPECT_GE(t.received, 495) << "of 500";
}

TEST_F(FaultLab, LinkLossDropsThatFractionAndTheSenderSeesNoError) {
  // Learn the addresses first: the lossy link loses ARP frames too, and a send waiting for a
  // lost ARP reply would be counted against the loss.
  Send("y", "x", kX, 10, 100, std::chrono::microseconds(1000));
  Send("x", "z", kZ, 10, 100, std::chrono::microseconds(1000));
  ASSERT_EQ(Lab("loss x 30"), 0);
  const int n = 3000;
  const Traffic in = Send("y", "x", kX, n, 100, std::chrono::microseconds(100));
  const Traffic out = Send("x", "z", kZ, n, 100, std::chrono::microseconds(100));
  // Binomial(3000, 0.7): sd 0.84 points; +-6 points is about 7 sd.
  EXPECT_NEAR(static_cast<double>(in.received) / n, 0.70, 0.06);
  EXPECT_NEAR(static_cast<double>(out.received) / n, 0.70, 0.06);
  // A lossy link loses frames silently; a drop in the sender's own output hook would not.
  EXPECT_EQ(in.send_errors + out.send_errors, 0);
  // The other links are untouched.
  const Traffic other = Send("y", "z", kZ, 500, 100, std::chrono::microseconds(200));
  EXPECT_GE(other.received, 495);
}

TEST_F(FaultLab, PartitionCutsTheGroupOffUntilHealed) {
  ASSERT_EQ(Lab("partition 0 x"), 0);
  const Traffic to_x = Send("y", "x", kX, 200, 100, std::chrono::microseconds(500));
  const Traffic from_x = Send("x", "z", kZ, 200, 100, std::chrono::microseconds(500));
  const Traffic outside = Send("y", "z", kZ, 200, 100, std::chrono::microseconds(500));
  EXPECT_EQ(to_x.received, 0);
  EXPECT_EQ(from_x.received, 0);
  EXPECT_GE(outside.received, 198);
  EXPECT_EQ(to_x.send_errors + from_x.send_errors, 0);
  ASSERT_EQ(Lab("heal"), 0);
  const Traffic healed = Send("y", "x", kX, 200, 100, std::chrono::microseconds(500));
  EXPECT_GE(healed.received, 198);
}

TEST_F(FaultLab, CapHoldsTheLinkNearItsRateBothWays) {
  // Offered: 1000-byte datagrams at 1 MB/s for 2 s. Uncapped nearly all arrive.
  const auto gap = std::chrono::microseconds(1000);
  const Traffic free_link = Send("y", "x", kX, 2000, 1000, gap);
  EXPECT_GE(free_link.bytes, 1'900'000);
  // Learn x <-> z's addresses first: behind a full capped queue an ARP reply waits its turn.
  Send("x", "z", kZ, 10, 100, std::chrono::microseconds(1000));
  ASSERT_EQ(Lab("cap x 64kbit"), 0);
  const auto linger = std::chrono::milliseconds(500);
  const Traffic in = Send("y", "x", kX, 2000, 1000, gap, linger);
  const Traffic out = Send("x", "z", kZ, 2000, 1000, gap, linger);
  // 64 kbit/s is 8,000 B/s: about 2.5 s x 8,000 = 20,000 B (IP/UDP headers count against the
  // rate, HTB lets a small burst through). Anything between a third and twice that is a cap.
  for (const Traffic& t : {in, out}) {
    EXPECT_GT(t.bytes, 6'000);
    EXPECT_LT(t.bytes, 40'000);
  }
}

TEST_F(FaultLab, CapSparesTheExemptHosts) {
  Send("z", "x", kX, 10, 100, std::chrono::microseconds(1000));  // learn addresses
  ASSERT_EQ(Lab("cap x 64kbit y"), 0);
  const auto gap = std::chrono::microseconds(1000);
  const auto linger = std::chrono::milliseconds(500);
  const Traffic exempt = Send("y", "x", kX, 2000, 1000, gap, linger);
  const Traffic capped = Send("z", "x", kX, 2000, 1000, gap, linger);
  EXPECT_GE(exempt.bytes, 1'900'000);
  EXPECT_LT(capped.bytes, 40'000);
  EXPECT_GT(capped.bytes, 6'000);
}

}  // namespace
