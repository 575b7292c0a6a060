// The viz commands as real processes over DDS, each test inside a private network namespace
// (unshare -n) on a domain of its own: record -> replay -> record keeps every sample, a recorder
// killed with SIGKILL leaves a readable recording, the monitor's screen shows the agents, and a
// recorded launch run draws the same picture as the in-process run.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "runtime/dds/topics.h"
#include "tests/viz/synthetic_recording.h"
#include "tests/viz/temp_dir.h"
#include "tools/viz/dds/recording_view.h"
#include "tools/viz/dds/topic_bridge.h"
#include "tools/viz/pose_decimator.h"
#include "tools/viz/recording.h"

namespace firefleet::viz {
namespace {

const std::string kFirefleet = FIREFLEET_BIN;

std::string TempPath(const std::string& name) { return testing::TempPath("dds", name); }

// A domain id no other test of this run uses.
int Domain(int offset) { return 100 + (getpid() % 20) * 5 + offset; }

// Runs `script` with bash inside a new network namespace with only loopback up. Returns the
// exit status, or -1 when namespaces are not available here.
int RunIsolated(const std::string& script) {
  static const bool can_unshare = std::system("unshare -n true >/dev/null 2>&1") == 0;
  if (!can_unshare) return -1;
  const std::string file = TempPath("script.sh");
  {
    std::ofstream out(file);
    out << "set -u\nip link set lo up\nF='" << kFirefleet << "'\n" << script << "\n";
  }
  const int rc = std::system(("unshare -n bash " + file).c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}

// Replays recording `in` as recorded into `record --until-result --out out` (plus `record_args`)
// on `domain`, isolated as RunIsolated; logs in in.log and out.log. Returns RunIsolated's status.
int ReplayIntoRecorder(const std::string& in, const std::string& out, int domain,
                       const std::string& record_args = "") {
  const std::string d = std::to_string(domain);
  return RunIsolated("$F record --domain " + d + " --out " + out +
                     " --overwrite --until-result --duration 40 " + record_args + " > " + out +
                     ".log 2>&1 &\nR=$!\n$F replay --domain " + d + " --in " + in +
                     " --speed 1 --wait 10 > " + in + ".log 2>&1\nP=$?\nwait $R\nexit $((P + $?))");
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Per topic: the samples of each instance (keyed topics) or all of them (unkeyed), in order.
using SampleSets = std::map<std::string, std::map<std::vector<std::uint8_t>, std::vector<std::vector<std::uint8_t>>>>;
SampleSets Load(const std::string& path) {
  static const std::set<std::string> kKeyed = {dds::kCameraTopic, dds::kBeaconTopic,
                                               dds::kCommandTopic, dds::kStatusTopic,
                                               dds::kRefillRequestTopic, dds::kRefillGrantTopic};
  RecordingReader r(path);
  SampleSets out;
  r.ForEach([&](const RecordedSample& s) {
    const std::string& topic = r.topics()[s.topic].name;
    std::vector<std::uint8_t> key;
    // The key (agent_id) is the first member, right after the 4-byte encapsulation header.
    if (kKeyed.count(topic) && s.data.size() >= 8) key.assign(s.data.begin() + 4, s.data.begin() + 8);
    out[topic][key].push_back(s.data);
    return true;
  });
  return out;
}

TEST(RecordReplay, RecordReplayRecordGivesTheSameSamples) {
  const std::string a = TempPath("a.db"), b = TempPath("b.db");
  core::WorldConfig config;
  config.agents = 4;
  // About 3,000 samples per second, several times a 10-agent launch run.
  const testing::SyntheticRun run = testing::WriteSyntheticRecording(a, config, 3, 4'000'000);
  const int rc = ReplayIntoRecorder(a, b, Domain(0));
  if (rc == -1) GTEST_SKIP() << "no network namespaces here (unshare -n)";
  ASSERT_EQ(rc, 0) << Slurp(a + ".log") << Slurp(b + ".log");
  const SampleSets want = Load(a), got = Load(b);
  EXPECT_EQ(RecordingReader(b).CountSamples(), run.samples);
  ASSERT_EQ(want.size(), got.size());
  for (const auto& [topic, instances] : want) {
    ASSERT_TRUE(got.count(topic)) << topic;
    EXPECT_EQ(instances.size(), got.at(topic).size()) << topic;
    size_t want_n = 0, got_n = 0;
    for (const auto& [key, v] : instances) want_n += v.size();
    for (const auto& [key, v] : got.at(topic)) got_n += v.size();
    EXPECT_TRUE(instances == got.at(topic))
        << "samples differ on " << topic << ": " << want_n << " recorded, " << got_n
        << " re-recorded";
  }
}

TEST(RecordReplay, RecorderKeepsRobotPosesThinnedToItsRate) {
  const std::string a = TempPath("robots.db"), b = TempPath("robots_rerecorded.db");
  core::WorldConfig config;
  config.forest.height = config.forest.width = 10;
  config.fires = 2;
  config.agents = 3;
  config.start_mode = core::StartMode::kUniform;
  const core::robots::Arena arena;
  // 30 control steps (0.99 s of simulated time) per lattice step, replayed at 40 ms per step:
  // ~2,250 poses per wall second, the rate of 3 robots at --time-scale 25.
  const testing::SyntheticRun run = testing::WriteSyntheticRecording(a, config, 4, 40'000'000, &arena, 30);
  // What the recorder should keep of them at 10 Hz of simulated time.
  PoseDecimator want(10.0);
  RecordingReader source(a);
  const int pose_topic = source.FindTopic(dds::kPoseTopic);
  source.ForEach([&](const RecordedSample& s) {
    msg::RobotPose p;
    if (s.topic == pose_topic && DecodeSample(s.data, &p)) {
      want.Keep({static_cast<int>(p.agent_id()), p.episode(), p.tau(), p.stamp_s(), p.has_goal(),
                 {p.goal_x(), p.goal_y()}});
    }
    return true;
  });
  ASSERT_EQ(want.kept() + want.dropped(), run.poses);
  ASSERT_GT(want.dropped(), want.kept());  // 30 poses per simulated second: most are thinned
  const int rc = ReplayIntoRecorder(a, b, Domain(4), "--pose-hz 10");
  if (rc == -1) GTEST_SKIP() << "no network namespaces here (unshare -n)";
  ASSERT_EQ(rc, 0) << Slurp(a + ".log") << Slurp(b + ".log");
  RecordingReader r(b);
  const int stored_topic = r.FindTopic(dds::kPoseTopic);
  std::int64_t stored = 0;
  r.ForEach([&](const RecordedSample& s) {
    stored += s.topic == stored_topic;
    return true;
  });
  // Best effort may lose a few poses on the way; the recorder never keeps more than its rate.
  EXPECT_LE(stored, want.kept());
  EXPECT_GE(stored, want.kept() * 9 / 10) << Slurp(b + ".log");
  EXPECT_NE(Slurp(b + ".log").find("poses: kept " + std::to_string(stored)), std::string::npos)
      << Slurp(b + ".log");
  // The re-recorded poses draw as the projector view.
  const ProjectorView view = ProjectorOfRecording(r, arena);
  EXPECT_EQ(view.robots.size(), 3u);
}

TEST(RecordReplay, KilledRecorderKeepsWhatItCommitted) {
  const std::string a = TempPath("long.db"), c = TempPath("killed.db");
  core::WorldConfig config;
  const testing::SyntheticRun run = testing::WriteSyntheticRecording(a, config, 3, 20'000'000);
  const int d = Domain(1);
  // Kill the recorder early in a ~4.5 s replay.
  const int rc = RunIsolated(
      "$F record --domain " + std::to_string(d) + " --out " + c +
      " --overwrite --commit-ms 100 > " + c + ".log 2>&1 &\nR=$!\n"
      "$F replay --domain " + std::to_string(d) + " --in " + a +
      " --wait 10 --linger 0 > /dev/null 2>&1 &\nP=$!\n"
      // Kill once the write-ahead log holds some 100 kB of committed samples.
      "for i in $(seq 200); do [ \"$(stat -c %s " + c + "-wal 2>/dev/null || echo 0)\" -gt 100000 ] && break; "
      "sleep 0.05; done\nkill -9 $R\nkill $P\nwait $P\nexit 0");
  if (rc == -1) GTEST_SKIP() << "no network namespaces here (unshare -n)";
  ASSERT_EQ(rc, 0);
  RecordingReader r(c);
  const std::int64_t n = r.CountSamples();
  EXPECT_GT(n, 100);
  EXPECT_LT(n, run.samples);
  // What survived decodes and draws: frames of the start of the episode.
  const EpisodeView view = ViewOfRecording(r);
  EXPECT_GE(view.forests.size(), 1u);
  EXPECT_EQ(view.agents(), config.agents);
}

TEST(Monitor, ScreenUnderTmuxShowsTheAgents) {
  if (std::system("command -v tmux >/dev/null 2>&1") != 0) GTEST_SKIP() << "tmux not installed";
  const std::string a = TempPath("mon.db"), screen = TempPath("screen.txt");
  core::WorldConfig config;
  config.agents = 6;
  testing::WriteSyntheticRecording(a, config, 4, 3'000'000);
  const int d = Domain(2);
  const std::string sock = "firefleet_viz_test_" + std::to_string(getpid());
  const int rc = RunIsolated(
      "tmux -L " + sock + " -f /dev/null new-session -d -x 150 -y 90 \"$F monitor --domain " +
      std::to_string(d) + " --duration 20; sleep 30\"\n"
      "$F replay --domain " + std::to_string(d) + " --in " + a + " --wait 10 > /dev/null 2>&1\n"
      "sleep 0.8\ntmux -L " + sock + " capture-pane -p > " + screen + "\n"
      "tmux -L " + sock + " kill-server\nexit 0");
  if (rc == -1) GTEST_SKIP() << "no network namespaces here (unshare -n)";
  ASSERT_EQ(rc, 0);
  const std::string text = Slurp(screen);
  EXPECT_NE(text.find("agent  pos"), std::string::npos) << text;
  for (int k = 0; k < config.agents; ++k) {
    EXPECT_NE(text.find("    " + std::to_string(k) + "  ("), std::string::npos)
        << "agent " << k << " missing:\n" << text;
  }
  EXPECT_NE(text.find("result: episode 0  seed 4"), std::string::npos) << text;
  EXPECT_NE(text.find("forest t "), std::string::npos) << text;
}

// The acceptance check of issue 5: a recording of a `launch` run (separate fire_server,
// uav_agent and base_station processes) draws byte-identical pictures to rendering the same
// episode in-process.
TEST(RecordLaunch, RecordingOfALaunchRunDrawsTheSamePictureAsTheRun) {
  const std::filesystem::path bin = std::filesystem::path(kFirefleet).parent_path();
  for (const char* node : {"fire_server", "uav_agent", "base_station"}) {
    if (!std::filesystem::exists(bin / node)) GTEST_SKIP() << node << " not built next to firefleet";
  }
  const std::string rec = TempPath("launch.db");
  // A short episode (168 steps) in which the agents still change the outcome.
  const std::string world = " --forest 20 --fires 2 --agents 3 --beta 0.8 --seed 3";
  const std::string d = std::to_string(Domain(3));
  const int rc = RunIsolated(
      // Shared memory: over UDP discovery a recorder on a loaded machine sometimes did not
      // discover fire_server before this short episode ended.
      "$F record --profile-name firefleet_shm --domain " + d + " --out " + rec +
      " --overwrite --until-result --duration 50 > " + rec + ".log 2>&1 &\nR=$!\n"
      // And fire_server waits for the recorder to match before the first step.
      "$F launch --profile-name firefleet_shm --domain " + d + world +
      " --wait-for-viewers 1 --quiet --json " +
      TempPath("launch.json") + " > " +
      rec + ".launch 2>&1\nL=$?\nwait $R\nexit $((L + $?))");
  if (rc == -1) GTEST_SKIP() << "no network namespaces here (unshare -n)";
  ASSERT_EQ(rc, 0) << Slurp(rec + ".launch") << Slurp(rec + ".log");
  // The recorder says what it missed (fire_server waits for its acknowledgements, so nothing),
  // and the launch says it played sim's episode exactly.
  EXPECT_NE(Slurp(rec + ".log").find("missed steps: 0 of"), std::string::npos) << Slurp(rec + ".log");
  EXPECT_NE(Slurp(TempPath("launch.json")).find("\"exact\": true"), std::string::npos)
      << Slurp(TempPath("launch.json"));
  const std::string out = TempPath("");
  ASSERT_EQ(std::system(("'" + kFirefleet + "' render --recording " + rec + " --png " + out +
                         "rec.png --gif " + out + "rec.gif > /dev/null && '" + kFirefleet +
                         "' render" + world + " --png " + out + "sim.png --gif " + out +
                         "sim.gif > /dev/null")
                            .c_str()),
            0);
  const bool same = Slurp(out + "rec.png") == Slurp(out + "sim.png") &&
                    Slurp(out + "rec.gif") == Slurp(out + "sim.gif");
  if (!same) {
    // Kept for a look (the temporary directory goes with the test): both pictures, the
    // recording and the logs.
    const std::filesystem::path keep =
        std::filesystem::temp_directory_path() / ("firefleet-record-launch-" + std::to_string(getpid()));
    std::filesystem::create_directories(keep);
    for (const std::string f : {"rec.png", "sim.png", "rec.gif", "sim.gif", "launch.db",
                                "launch.db.log", "launch.db.launch", "launch.json"}) {
      std::error_code ec;
      std::filesystem::copy_file(out + f, keep / f, ec);
    }
    ADD_FAILURE() << "the recording's pictures differ from the in-process ones; kept in " << keep;
  }
  EXPECT_GT(Slurp(out + "sim.gif").size(), 1000u);
}

}  // namespace
}  // namespace firefleet::viz
