// DDS Security tests: `firefleet launch --secure` (the real binaries, PKI-DH authentication,
// access control, AES-GCM encryption) on a private DDS domain per test, inside a private
// network namespace (in_netns.sh). The test process itself is the observer and the intruder.
// Domains 225..230 (tests/dds/multiprocess_test.cc uses 201..206, tests/faults 180..221).
//
//   IdentitiesPartitionsAndBadDirectories   identity/partition names; bad directories and a
//                                            certificate of another CA are errors
//   SecureLaunchMatchesInProcessDigest      secure run == core::RunEpisode (== `firefleet sim`)
//   UnauthenticatedIntruderIsIgnored         no identity: not matched, sees nothing, changes
//   nothing IntruderWithForeignCaIsIgnored           a valid-looking identity of another CA: the
//   same InsecureRunLetsTheSameIntruderIn         the same intruder with security off gets data in
//   and
//                                            out: the two tests above can fail
//   AgentIdentityCannotSpeakForAnotherAgent  agent_1's real identity sending as agents 0, 2, 3:
//                                            rejected (not_authorized), digest unchanged; its
//                                            writers cannot even join partition agent_2
//   NoPlaintextOnTheWireWhenSecure           a capture of lo (UDP only) shows the AgentStatus
//                                            policy string and topic names in clear without
//                                            security, and not with it
#include "runtime/dds/security.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <memory>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "runtime/cli/world_options.h"
#include "runtime/core/check.h"
#include "runtime/core/policy.h"
#include "runtime/core/simulator.h"
#include "runtime/dds/dds_options.h"
#include "runtime/dds/participant.h"
#include "runtime/dds/topics.h"
#include "tests/dds/process_test_util.h"
#include <arpa/inet.h>
#include <linux/if_ether.h>
#include <linux/if_packet.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>

namespace firefleet {
namespace {

using testing::BinDir;
using testing::Process;
using Clock = std::chrono::steady_clock;

constexpr int kAgents = 4;
constexpr int kForest = 20;
constexpr int kFires = 2;

// What `firefleet sim --forest 20 --fires 2 --agents 4 --seed S` computes.
core::EpisodeResult Reference(long long seed) {
  core::WorldConfig c;
  c.forest.height = c.forest.width = kForest;
  c.fires = kFires;
  c.agents = kAgents;
  core::HeuristicPolicy policy;
  return core::RunEpisode(c, static_cast<std::uint64_t>(seed), &policy);
}

// Runs make-security.sh DIR AGENTS.
void MakeIdentities(const std::string& dir) {
  const std::string cmd = "bash " + dds::MakeSecurityScript() + " " + dir + " " +
                          std::to_string(kAgents) + " > " + dir + ".log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << testing::ReadFile(dir + ".log");
}

// `firefleet launch` of the 20 x 20 world with the DDS options `dds` (domain, profile, security).
// `viewers`: observers fire_server waits for before the first step (launch --wait-for-viewers),
// so that a short episode cannot end before their authentication handshake does. `radio`: ""
// = launch's default.
std::unique_ptr<Process> Launch(long long seed, const dds::ParticipantOptions& dds,
                                const std::string& dir, int viewers = 0,
                                const std::string& radio = "") {
  cli::CommonOptions world;
  world.world.forest.height = kForest;
  world.world.fires = kFires;
  world.world.agents = kAgents;
  world.seed = seed;
  world.json = dir + "/launch.json";
  std::vector<std::string> argv = {BinDir() + "/firefleet", "launch", "--quiet", "--logs", dir};
  for (const std::vector<std::string>& part : {cli::ToArgs(world), dds::DdsArgs(dds)}) {
    argv.insert(argv.end(), part.begin(), part.end());
  }
  if (viewers > 0) argv.insert(argv.end(), {"--wait-for-viewers", std::to_string(viewers)});
  if (!radio.empty()) argv.insert(argv.end(), {"--radio", radio});
  return std::make_unique<Process>(argv, dir + "/launch.log");
}

nlohmann::json FinishLaunch(Process& launch, const std::string& dir) {
  EXPECT_TRUE(launch.Wait(180000)) << "launch did not finish";
  EXPECT_TRUE(launch.exited_ok()) << launch.log();
  if (!launch.exited_ok()) return nlohmann::json::object();
  return nlohmann::json::parse(testing::ReadFile(dir + "/launch.json"));
}

void ExpectReferenceEpisode(const nlohmann::json& j, long long seed) {
  const core::EpisodeResult ref = Reference(seed);
  ASSERT_TRUE(j.contains("forest_digest")) << j.dump();
  EXPECT_EQ(j.at("forest_digest").get<std::string>(), ref.forest_digest);
  EXPECT_EQ(j.at("tau_final").get<long long>(), ref.tau_final);
  EXPECT_DOUBLE_EQ(j.at("f").get<double>(), ref.f);
}

// Every log the launch's children wrote, concatenated.
std::string ChildLogs(const std::string& dir) {
  std::string all;
  for (const std::string name : {"fire_server.log", "base_station.log"}) {
    all += testing::ReadFile(dir + "/" + name);
  }
  for (int k = 0; k < kAgents; ++k) {
    all += testing::ReadFile(dir + "/uav_agent_" + std::to_string(k) + ".log");
  }
  return all;
}

// A participant of the test: reads the clock, the cameras and the statuses, and writes hostile
// commands, beacons and statuses. As an observer it uses the `observer` identity; as an
// intruder whatever the test gives it.
class Peer {
 public:
  explicit Peer(const dds::ParticipantOptions& o)
      : participant_(o),
        ticks_(participant_, dds::kTickTopic, dds::kTickQos),
        cameras_(participant_, dds::kCameraTopic, dds::kCameraQos),
        forest_(participant_, dds::kForestTopic, dds::kForestQos) {}

  // Adds the writers of an intruder (agent topics).
  void Arm() {
    commands_ = std::make_unique<dds::Writer<msg::AgentCommand>>(participant_, dds::kCommandTopic,
                                                                 dds::kCommandWriterQos);
    beacons_ = std::make_unique<dds::Writer<msg::Beacon>>(participant_, dds::kBeaconTopic,
                                                          dds::kBeaconQos);
    statuses_ = std::make_unique<dds::Writer<msg::AgentStatus>>(participant_, dds::kStatusTopic,
                                                                dds::kStatusQos);
  }

  // Drains the readers; returns the latest tau seen (-1 before the first tick).
  std::int64_t Poll() {
    msg::WorldTick t;
    while (ticks_.Take(t)) {
      ++ticks_seen_;
      tau_ = std::max<std::int64_t>(tau_, t.tau());
    }
    msg::CameraImage c;
    while (cameras_.Take(c)) ++cameras_seen_;
    return tau_;
  }
  std::int64_t WaitForTau(std::int64_t tau, int ms) {
    const auto deadline = Clock::now() + std::chrono::milliseconds(ms);
    while (Poll() < tau && Clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return tau_;
  }

  // One volley as every agent id in `ids`: a plausible command for `tau` (or the guess when
  // no tick was seen), a beacon far from everything, and a "ready" status.
  void Volley(const std::vector<int>& ids, std::int64_t tau) {
    for (int id : ids) {
      msg::AgentCommand c;
      c.agent_id(static_cast<std::uint32_t>(id));
      c.episode(0);
      c.tau(tau);
      c.dx(1);
      c.dy(-1);
      c.drop(true);
      commands_->Write(c);
      msg::Beacon b;
      b.agent_id(static_cast<std::uint32_t>(id));
      b.episode(0);
      b.tau(tau);
      b.x(1);
      b.y(1);
      beacons_->Write(b);
      msg::AgentStatus s;
      s.agent_id(static_cast<std::uint32_t>(id));
      s.tau(tau);
      s.ready(true);
      s.policy("intruder");
      statuses_->Write(s);
      ++sent_;
    }
  }

  // Volleys until `launch` exits: at the tau it sees, or counting up when it sees none.
  void FloodUntilExit(Process& launch, const std::vector<int>& ids) {
    std::int64_t guess = 0;
    while (launch.running()) {
      const std::int64_t tau = Poll();
      Volley(ids, tau >= 0 ? tau : guess++ % 200);
      max_matched_ = std::max(max_matched_, matched_writers() + matched_readers());
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    Poll();
  }

  int matched_writers() const {
    return commands_ ? commands_->matched() + beacons_->matched() + statuses_->matched() : 0;
  }
  int matched_readers() const { return ticks_.matched() + cameras_.matched(); }
  // The most writers + readers matched at once while flooding.
  int max_matched() const { return max_matched_; }
  long long ticks_seen() const { return ticks_seen_; }
  long long cameras_seen() const { return cameras_seen_; }
  long long sent() const { return sent_; }
  dds::Participant& participant() { return participant_; }

 private:
  dds::Participant participant_;
  dds::Reader<msg::WorldTick> ticks_;
  dds::Reader<msg::CameraImage> cameras_;
  dds::Reader<msg::ForestFrame> forest_;  // makes it a viewer fire_server can wait for
  std::unique_ptr<dds::Writer<msg::AgentCommand>> commands_;
  std::unique_ptr<dds::Writer<msg::Beacon>> beacons_;
  std::unique_ptr<dds::Writer<msg::AgentStatus>> statuses_;
  std::int64_t tau_ = -1;
  long long ticks_seen_ = 0;
  long long cameras_seen_ = 0;
  long long sent_ = 0;
  int max_matched_ = 0;
};

dds::ParticipantOptions Options(int domain, const std::string& name,
                                const std::string& security_dir, const std::string& identity) {
  dds::ParticipantOptions o;
  o.domain_id = domain;
  o.name = name;
  o.security_dir = security_dir;
  o.identity = identity;
  return o;
}

TEST(DdsSecurity, IdentitiesPartitionsAndBadDirectories) {
  EXPECT_EQ(dds::IdentityForName("uav_agent_12"), "agent_12");
  EXPECT_EQ(dds::IdentityForName("fire_server"), "fire_server");
  EXPECT_EQ(dds::IdentityForName("base_station"), "base_station");
  EXPECT_EQ(dds::IdentityForName("uav_agent_x"), "observer");
  EXPECT_EQ(dds::IdentityForName("firefleet_record"), "observer");
  EXPECT_EQ(dds::WriterPartitionFor("agent_3"), "agent_3");
  EXPECT_EQ(dds::WriterPartitionFor("observer"), "");
  EXPECT_EQ(dds::AgentOfPartition("agent_0"), 0);
  EXPECT_EQ(dds::AgentOfPartition("agent_42"), 42);
  for (const char* bad : {"agent_", "agent_01", "agent_*", "agent_1x", "xagent_1", "", "*"}) {
    EXPECT_EQ(dds::AgentOfPartition(bad), -1) << bad;
  }
  const std::string dir = testing::TestDir("identities");
  EXPECT_THROW(dds::SecurityProperties(dir + "/missing", "agent_0"), firefleet::Error);
  MakeIdentities(dir + "/ids");
  EXPECT_EQ(dds::SecurityProperties(dir + "/ids", "agent_3").size(), 9u);
  EXPECT_FALSE(dds::MissingSecurityFiles(dir + "/ids", "agent_4").empty());  // 4 agents made
  EXPECT_THROW(dds::SecurityProperties(dir + "/ids", "agent_4"), firefleet::Error);
  // A participant refuses --secure without a directory, and a certificate of another CA.
  dds::ParticipantOptions o = Options(225, "fire_server", "", "");
  o.secure = true;
  EXPECT_THROW(dds::Participant p(o), firefleet::Error);
  MakeIdentities(dir + "/other");
  std::filesystem::copy_file(dir + "/other/fire_server_cert.pem", dir + "/ids/fire_server_cert.pem",
                             std::filesystem::copy_options::overwrite_existing);
  EXPECT_THROW(dds::Participant p(Options(225, "fire_server", dir + "/ids", "")),
               firefleet::Error);
}

TEST(DdsSecurity, SecureLaunchMatchesInProcessDigest) {
  const long long seed = 2;
  const std::string dir = testing::TestDir("secure-launch");
  dds::ParticipantOptions dds;
  dds.domain_id = 225;
  dds.secure = true;
  auto launch = Launch(seed, dds, dir);
  const nlohmann::json j = FinishLaunch(*launch, dir);
  ExpectReferenceEpisode(j, seed);
  EXPECT_TRUE(j.value("secure", false));
  // launch made the identities in its output directory, and nobody was refused.
  EXPECT_TRUE(dds::MissingSecurityFiles(dir + "/security", "agent_3").empty());
  const std::string logs = ChildLogs(dir);
  EXPECT_EQ(logs.find("Error"), std::string::npos) << logs;
  EXPECT_EQ(logs.find("failed authentication"), std::string::npos) << logs;
}

// What a run with an intruder produced.
struct IntruderRun {
  nlohmann::json launch;
  long long intruder_ticks = 0;
  long long intruder_cameras = 0;
  int intruder_matched = 0;
  long long sent = 0;
  std::string logs;
};

// A launch (secure when `security_dir` is set) with the test observing it (as `observer`) and
// an intruder participant made from `intruder` flooding agent ids `ids` for the whole episode.
IntruderRun RunWithIntruder(long long seed, int domain, const std::string& dir,
                            const std::string& security_dir,
                            const dds::ParticipantOptions& intruder_options,
                            const std::vector<int>& ids, const std::string& radio = "",
                            int viewers = 1) {
  IntruderRun run;
  dds::ParticipantOptions launch_dds;
  launch_dds.domain_id = domain;
  launch_dds.security_dir = security_dir;
  Peer observer(Options(domain, "test_observer", security_dir, "observer"));
  Peer intruder(intruder_options);  // there from the start: discovery is attacked too
  intruder.Arm();
  // The observer (authenticated) is a viewer: the fleet starts once it has matched; with
  // `viewers` 2 also once an intruder that can authenticate has (its flood then reaches a fleet
  // whose short episode has not ended yet).
  auto launch = Launch(seed, launch_dds, dir, viewers, radio);
  EXPECT_GE(observer.WaitForTau(0, 90000), 0) << launch->log();
  intruder.FloodUntilExit(*launch, ids);
  run.launch = FinishLaunch(*launch, dir);
  run.intruder_ticks = intruder.ticks_seen();
  run.intruder_cameras = intruder.cameras_seen();
  run.intruder_matched = intruder.max_matched();
  run.sent = intruder.sent();
  run.logs = ChildLogs(dir) + launch->log();  // the agents' logs, and fire_server's stderr
  EXPECT_GT(observer.ticks_seen(), 0);
  return run;
}

void ExpectIntruderShutOut(const IntruderRun& run, long long seed) {
  ExpectReferenceEpisode(run.launch, seed);
  EXPECT_GT(run.sent, 100);
  EXPECT_EQ(run.intruder_ticks, 0);
  EXPECT_EQ(run.intruder_cameras, 0);
  EXPECT_EQ(run.intruder_matched, 0);
  // None of its samples reached the server: nothing to reject.
  EXPECT_EQ(run.launch.value("rejects", std::string("?")), "none");
}

TEST(DdsSecurity, UnauthenticatedIntruderIsIgnored) {
  const long long seed = 3;
  const std::string dir = testing::TestDir("intruder-none");
  const std::string sec = dir + "/security";
  MakeIdentities(sec);
  const IntruderRun run =
      RunWithIntruder(seed, 226, dir, sec, Options(226, "intruder", "", "observer"), {0, 1, 2, 3});
  ExpectIntruderShutOut(run, seed);
}

TEST(DdsSecurity, IntruderWithForeignCaIsIgnored) {
  const long long seed = 3;
  const std::string dir = testing::TestDir("intruder-foreign");
  const std::string sec = dir + "/security";
  const std::string forged = dir + "/forged";
  MakeIdentities(sec);
  MakeIdentities(forged);  // the same names, another CA: agent_1 "signed" by a stranger
  const IntruderRun run = RunWithIntruder(
      seed, 227, dir, sec, Options(227, "uav_agent_1", forged, "agent_1"), {0, 1, 2, 3});
  ExpectIntruderShutOut(run, seed);
  EXPECT_NE(run.logs.find("failed authentication"), std::string::npos) << run.logs;
}

TEST(DdsSecurity, InsecureRunLetsTheSameIntruderIn) {
  // The intruder of UnauthenticatedIntruderIsIgnored with security off: it reads the cameras
  // and the clock, and its commands reach the server (rejected there by the plain checks).
  const long long seed = 3;
  const std::string dir = testing::TestDir("intruder-insecure");
  const IntruderRun run = RunWithIntruder(seed, 228, dir, "",
                                          Options(228, "intruder", "", "observer"), {0, 1, 2, 3},
                                          "", 2);
  EXPECT_GT(run.intruder_ticks, 0);
  EXPECT_GT(run.intruder_cameras, 0);
  EXPECT_GT(run.intruder_matched, 0);
  EXPECT_NE(run.launch.value("rejects", std::string("none")), "none") << run.launch.dump();
}

TEST(DdsSecurity, AgentIdentityCannotSpeakForAnotherAgent) {
  const long long seed = 1;
  const int domain = 229;
  const std::string dir = testing::TestDir("impostor");
  const std::string sec = dir + "/security";
  MakeIdentities(sec);
  {
    // Access control: agent_1's writers may not even join partition agent_2.
    dds::ParticipantOptions o = Options(domain, "impostor_probe", sec, "agent_1");
    o.writer_partition = "agent_2";
    dds::Participant p(o);
    EXPECT_THROW(dds::Writer<msg::AgentCommand>(p, dds::kCommandTopic, dds::kCommandWriterQos),
                 firefleet::Error);
  }
  // agent_1's valid identity, in its own partition agent_1, claiming to be agents 0, 2 and 3.
  // Relayed radio: fire_server reads beacons and so has forged ones to refuse (fused, nobody
  // reads beacons at all).
  const IntruderRun run = RunWithIntruder(seed, domain, dir, sec,
                                          Options(domain, "impostor", sec, "agent_1"), {0, 2, 3},
                                          "relay", 2);
  ExpectReferenceEpisode(run.launch, seed);
  EXPECT_GT(run.intruder_ticks, 0) << "an authenticated agent identity may read the clock";
  const std::string rejects = run.launch.value("rejects", std::string());
  EXPECT_NE(rejects.find("not_authorized"), std::string::npos) << rejects;
  // The forged beacons were refused too (by fire_server, which relays the radio here; with
  // --radio direct each agent refuses them).
  EXPECT_NE(run.logs.find("firefleet/radio/beacon sample (not_authorized)"), std::string::npos)
      << run.logs;
}

// Counts, on every frame of `lo`, the frames holding RTPS messages and those holding `needle`.
class LoopbackCapture {
 public:
  explicit LoopbackCapture(std::vector<std::string> needles)
      : needles_(std::move(needles)), hits_(needles_.size()) {
    fd_ = socket(AF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
    FIREFLEET_THROW_UNLESS(fd_ >= 0, "AF_PACKET socket: not root in the namespace?");
    sockaddr_ll addr{};
    addr.sll_family = AF_PACKET;
    addr.sll_protocol = htons(ETH_P_ALL);
    addr.sll_ifindex = static_cast<int>(if_nametoindex("lo"));
    FIREFLEET_THROW_UNLESS(bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0,
                           "cannot bind the capture to lo");
    thread_ = std::thread([this] { Run(); });
  }
  ~LoopbackCapture() {
    Stop();
    close(fd_);
  }
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  long long rtps_frames() const { return rtps_; }
  long long bytes() const { return bytes_; }
  long long hits(std::size_t i) const { return hits_[i]; }

 private:
  void Run() {
    std::vector<char> buf(70000);
    while (!stop_) {
      pollfd p{fd_, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      const ssize_t n = recv(fd_, buf.data(), buf.size(), 0);
      if (n <= 0) continue;
      const std::string_view frame(buf.data(), static_cast<std::size_t>(n));
      bytes_ += n;
      if (frame.find("RTPS") != std::string_view::npos) ++rtps_;
      for (std::size_t i = 0; i < needles_.size(); ++i) {
        if (frame.find(needles_[i]) != std::string_view::npos) ++hits_[i];
      }
    }
  }

  std::vector<std::string> needles_;
  std::vector<long long> hits_;
  int fd_ = -1;
  std::atomic<bool> stop_{false};
  long long rtps_ = 0;
  long long bytes_ = 0;
  std::thread thread_;
};

TEST(DdsSecurity, NoPlaintextOnTheWireWhenSecure) {
  const long long seed = 1;
  const int domain = 230;
  const int probe = socket(AF_PACKET, SOCK_RAW, htons(ETH_P_ALL));
  if (probe < 0) GTEST_SKIP() << "capturing lo needs CAP_NET_RAW (root in the namespace)";
  close(probe);
  // AgentStatus.policy of every agent, and a type name from endpoint discovery. (Topic names
  // are no good: the permissions document, topics and partitions included, travels in clear in
  // the authentication handshake, as DDS Security specifies.)
  const std::vector<std::string> needles = {"heuristic", "firefleet::msg::AgentStatus"};
  for (const bool secure : {false, true}) {
    SCOPED_TRACE(secure ? "secure" : "insecure");
    const std::string dir = testing::TestDir(secure ? "capture-secure" : "capture-insecure");
    dds::ParticipantOptions dds;
    dds.domain_id = domain;
    dds.profile_name = "firefleet_udp_only";
    dds.secure = secure;
    LoopbackCapture capture(needles);
    auto launch = Launch(seed, dds, dir);
    const nlohmann::json j = FinishLaunch(*launch, dir);
    capture.Stop();
    ExpectReferenceEpisode(j, seed);
    EXPECT_GT(capture.rtps_frames(), 100) << "no RTPS traffic captured on lo";
    std::printf("capture %s: %lld bytes, %lld RTPS frames, '%s' in %lld, '%s' in %lld\n",
                secure ? "secure" : "insecure", capture.bytes(), capture.rtps_frames(),
                needles[0].c_str(), capture.hits(0), needles[1].c_str(), capture.hits(1));
    for (std::size_t i = 0; i < needles.size(); ++i) {
      if (secure) {
        EXPECT_EQ(capture.hits(i), 0) << "'" << needles[i] << "' in clear";
      } else {
        EXPECT_GT(capture.hits(i), 0) << "'" << needles[i] << "' not seen: the capture is blind";
      }
    }
  }
}

}  // namespace
}  // namespace firefleet
