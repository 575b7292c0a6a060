// firefleet bench-dds: lock-step agent steps per second of the multi-process runtime for a few
// fleet sizes, printed beside a raw Fast DDS round trip between two processes measured in the
// same run with the same profile. The floor of one lock-step step is three one-way hops (image
// -> beacon -> command; the beacon exchange runs in parallel), i.e. 1.5 round trips.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "runtime/core/check.h"
#include "runtime/process/child_process.h"
#include "runtime/dds/dds_options.h"
#include "runtime/dds/stop_signal.h"
#include "runtime/dds/topics.h"
#include "tools/commands.h"
#include "tools/world_options.h"

namespace firefleet::tools {

namespace {

using Clock = std::chrono::steady_clock;
constexpr const char* kPingTopic = "firefleet/bench/ping";
constexpr const char* kPongTopic = "firefleet/bench/pong";
constexpr dds::TopicQos kBenchQos{true, false, 1};  // like a command: reliable, keep last 1

// Echo side of the round trip: answers every ping until a signal arrives.
int RunEcho(const dds::ParticipantOptions& options) {
  dds::StopSignal stop;
  dds::Participant participant(options);
  dds::Reader<msg::Beacon> ping(participant, kPingTopic, kBenchQos);
  dds::Writer<msg::Beacon> pong(participant, kPongTopic, kBenchQos);
  dds::Waker& waker = participant.waker();
  msg::Beacon b;
  while (!stop.stop()) {
    const std::uint64_t seen = waker.generation();
    while (ping.Take(b)) pong.Write(b);
    waker.WaitUntil(seen, Clock::now() + std::chrono::milliseconds(100));
  }
  return 0;
}

struct RoundTrip {
  double median_us = 0;
  double mean_us = 0;
  double p99_us = 0;
  double discovery_s = 0;
};

RoundTrip MeasureRoundTrip(const dds::ParticipantOptions& options, int count) {
  dds::Participant participant(options);
  dds::Writer<msg::Beacon> ping(participant, kPingTopic, kBenchQos);
  dds::Reader<msg::Beacon> pong(participant, kPongTopic, kBenchQos);
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  std::vector<std::string> echo_argv = {self, "bench-dds", "--echo"};
  const std::vector<std::string> dds_args = dds::DdsArgs(options);
  echo_argv.insert(echo_argv.end(), dds_args.begin(), dds_args.end());
  process::ChildProcess echo(echo_argv);
  dds::Waker& waker = participant.waker();
  const Clock::time_point start = Clock::now();
  while (ping.matched() < 1 || pong.matched() < 1) {
    FIREFLEET_THROW_UNLESS(Clock::now() - start < std::chrono::seconds(60),
                           "bench-dds: the echo process was not discovered in 60 s");
    waker.WaitUntil(waker.generation(), Clock::now() + std::chrono::milliseconds(10));
  }
  RoundTrip r;
  r.discovery_s = std::chrono::duration<double>(Clock::now() - start).count();
  std::vector<double> us;
  msg::Beacon b;
  const int warmup = std::min(100, count);
  for (int i = 0; i < count + warmup; ++i) {
    b.tau(i);
    const Clock::time_point t0 = Clock::now();
    const std::uint64_t seen = waker.generation();
    ping.Write(b);
    bool got = false;
    std::uint64_t g = seen;
    const Clock::time_point deadline = t0 + std::chrono::seconds(2);
    while (!got && Clock::now() < deadline) {
      msg::Beacon reply;
      while (pong.Take(reply)) got = got || reply.tau() == i;
      if (got) break;
      waker.WaitUntil(g, deadline);
      g = waker.generation();
    }
    const double dt = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    if (i >= warmup && got) us.push_back(dt);
  }
  echo.Stop(5000);
  FIREFLEET_THROW_UNLESS(!us.empty(), "bench-dds: no round trip completed");
  std::sort(us.begin(), us.end());
  r.median_us = us[us.size() / 2];
  r.p99_us = us[std::min(us.size() - 1, us.size() * 99 / 100)];
  double sum = 0;
  for (double v : us) sum += v;
  r.mean_us = sum / us.size();
  return r;
}

std::vector<int> ParseList(const std::string& s) {
  std::vector<int> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    FIREFLEET_THROW_UNLESS(!item.empty() && item.find_first_not_of("0123456789") == std::string::npos,
                           "--agents must be a comma-separated list of numbers, got '", s, "'");
    out.push_back(std::stoi(item));
    FIREFLEET_THROW_UNLESS(out.back() >= 1 && out.back() <= 200, "--agents entries must be in "
                           "[1, 200], got ", out.back());
  }
  FIREFLEET_THROW_UNLESS(!out.empty(), "--agents is empty");
  return out;
}

}  // namespace

int RunDdsBench(int argc, char** argv) {
  dds::ParticipantOptions dds_options;
  std::string agents_list = "10,50";
  int t_limit = 20;
  int round_trips = 2000;
  long long seed = 0;
  bool echo = false;
  bool discovery_server = false;
  std::string radio = "relay";
  std::string json;
  po::options_description desc("bench-dds options");
  dds::AddDdsOptions(desc, dds_options, /*with_discovery_server=*/false);
  // clang-format off
  desc.add_options()
      ("agents", po::value(&agents_list)->default_value("10,50"), "fleet sizes, e.g. 10,50,100")
      ("t-limit", po::value(&t_limit)->default_value(20),
       "model updates per measured episode (u_limit 6 steps each)")
      ("round-trips", po::value(&round_trips)->default_value(2000), "raw round trips to time")
      ("seed", po::value(&seed)->default_value(0), "world seed")
      ("radio", po::value(&radio)->default_value("relay"), "relay | direct (see launch --help)")
      ("discovery-server", po::bool_switch(&discovery_server),
       "run the fleets through a Discovery Server on 127.0.0.1")
      ("json", po::value(&json), "write the figures as JSON to FILE ('-' = stdout)")
      ("echo", po::bool_switch(&echo), "internal: be the echo side of the round trip");
  // clang-format on
  po::variables_map vm;
  if (!ParseCommandLine(argc, argv, desc,
                        "usage: firefleet bench-dds [options]\n"
                        "Lock-step agent steps/s for each fleet size beside a raw Fast DDS round "
                        "trip, all in this run.",
                        vm)) {
    return 0;
  }
  dds_options.name = echo ? "bench_echo" : "bench_ping";
  if (echo) return RunEcho(dds_options);
  const std::vector<int> sizes = ParseList(agents_list);
  FIREFLEET_THROW_UNLESS(t_limit >= 1, "--t-limit must be >= 1, got ", t_limit);
  FIREFLEET_THROW_UNLESS(round_trips >= 10, "--round-trips must be >= 10, got ", round_trips);

  const RoundTrip rt = MeasureRoundTrip(dds_options, round_trips);
  const double floor_ms = 1.5 * rt.median_us / 1000.0;
  std::printf("raw Fast DDS round trip (2 processes, reliable, profile %s): median %.0f us, "
              "mean %.0f us, p99 %.0f us\n",
              dds_options.profile_name.c_str(), rt.median_us, rt.mean_us, rt.p99_us);
  std::printf("floor of one lock-step step (1.5 round trips): %.2f ms = %.0f steps/s\n\n",
              floor_ms, 1000.0 / floor_ms);
  std::printf("radio: %s\n", radio.c_str());
  std::printf("%7s %9s %9s %9s %14s %12s %14s %14s\n", "agents", "steps/s", "ms/step",
              "x floor", "agent-steps/s", "discovery_s", "agent RSS MB", "server RSS MB");
  nlohmann::json rows = nlohmann::json::array();
  const std::string dir = std::filesystem::temp_directory_path() /
                          ("firefleet-bench-dds-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  for (size_t i = 0; i < sizes.size(); ++i) {
    const int c = sizes[i];
    const std::string out = dir + "/launch_" + std::to_string(c) + ".json";
    // The world and DDS parts of launch's command line come from their ToArgs.
    CommonOptions world;
    world.world.agents = c;
    world.world.t_limit = t_limit;
    world.seed = seed;
    world.json = out;
    dds::ParticipantOptions fleet_dds = dds_options;
    fleet_dds.domain_id = dds_options.domain_id + 1 + static_cast<int>(i);
    std::vector<std::string> a = {"firefleet launch"};
    for (const std::vector<std::string>& part :
         {ToArgs(world), dds::DdsArgs(fleet_dds),
          std::vector<std::string>{"--radio", radio, "--quiet", "--logs",
                                   dir + "/logs_" + std::to_string(c)}}) {
      a.insert(a.end(), part.begin(), part.end());
    }
    if (discovery_server) a.push_back("--discovery-server");
    std::vector<char*> args;
    for (auto& s : a) args.push_back(s.data());
    std::fflush(stdout);
    // launch prints its outcome on stdout: keep the table clean.
    const int saved = dup(STDOUT_FILENO);
    FILE* sink = std::fopen("/dev/null", "w");
    dup2(fileno(sink), STDOUT_FILENO);
    const int rc = RunLaunch(static_cast<int>(args.size()), args.data());
    std::fflush(stdout);
    dup2(saved, STDOUT_FILENO);
    close(saved);
    std::fclose(sink);
    FIREFLEET_THROW_UNLESS(rc == 0, "bench-dds: launch with ", c, " agents failed (", rc, ")");
    std::ifstream in(out);
    const nlohmann::json r = nlohmann::json::parse(in);
    const double steps_per_s = r.at("tau_per_s").get<double>();
    const double ms = steps_per_s > 0 ? 1000.0 / steps_per_s : 0.0;
    const double agent_mb = r.at("rss_kb").at("uav_agent_max").get<double>() / 1024.0;
    const double server_mb = r.at("rss_kb").value("fire_server", 0.0) / 1024.0;
    std::printf("%7d %9.1f %9.2f %9.1f %14.0f %12.2f %14.1f %14.1f\n", c, steps_per_s, ms,
                ms / floor_ms, steps_per_s * c, r.at("discovery_s").get<double>(), agent_mb,
                server_mb);
    std::fflush(stdout);
    rows.push_back({{"agents", c},
                    {"steps_per_s", steps_per_s},
                    {"ms_per_step", ms},
                    {"x_floor", ms / floor_ms},
                    {"agent_steps_per_s", steps_per_s * c},
                    {"tau_final", r.at("tau_final")},
                    {"discovery_s", r.at("discovery_s")},
                    {"wall_s", r.at("wall_s")},
                    {"rss_kb", r.at("rss_kb")}});
  }
  WriteJson({{"round_trip_us", {{"median", rt.median_us}, {"mean", rt.mean_us},
                                {"p99", rt.p99_us}}},
             {"floor_ms_per_step", floor_ms},
             {"profile", dds_options.profile_name},
             {"radio", radio},
             {"fleets", rows}},
            json);
  return 0;
}

}  // namespace firefleet::tools
