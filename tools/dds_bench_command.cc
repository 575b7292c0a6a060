// firefleet bench-dds: lock-step agent steps per second of the multi-process runtime for a few
// fleet sizes, printed beside a raw Fast DDS round trip between two processes measured in the
// same run with the same profile. The floor of one lock-step step is its one-way hops in series:
// direct 3 (image -> beacon -> command; the beacon exchange runs in parallel), i.e. 1.5 round
// trips; relay 4 (image -> beacon -> frame -> command), 2 round trips; fused 2 (step input ->
// command), 1 round trip. Several radios and repeats run interleaved in one run, so that their
// ratios share the machine's load; each launch is checked against the in-process episode.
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
#include "runtime/core/learning/policy_factory.h"
#include "runtime/core/simulator.h"
#include "runtime/process/child_process.h"
#include "runtime/dds/convert.h"
#include "runtime/dds/dds_options.h"
#include "runtime/dds/stop_signal.h"
#include "runtime/dds/topics.h"
#include "tools/commands.h"
#include "tools/launch_command.h"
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

// The one-way hops a lock-step step needs in series, in round trips.
double FloorRoundTrips(dds::Radio r) {
  switch (r) {
    case dds::Radio::kDirect: return 1.5;
    case dds::Radio::kRelay: return 2.0;
    case dds::Radio::kFused: return 1.0;
  }
  return 1.5;
}

std::vector<std::string> ParseRadios(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    dds::ParseRadio(item);  // throws on a bad name
    out.push_back(item);
  }
  FIREFLEET_THROW_UNLESS(!out.empty(), "--radio is empty");
  return out;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double LoadAverage() {
  std::ifstream in("/proc/loadavg");
  double load = 0;
  in >> load;
  return load;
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
  std::string radio = "fused";  // launch's default
  int repeat = 1;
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
      ("radio", po::value(&radio)->default_value("fused"),
       "radios to compare, e.g. relay,fused (relay | fused | direct, see launch --help)")
      ("repeat", po::value(&repeat)->default_value(1),
       "launches per fleet size and radio, interleaved; the table shows medians")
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
  FIREFLEET_THROW_UNLESS(repeat >= 1 && repeat <= 99, "--repeat must be in [1, 99], got ", repeat);
  const std::vector<std::string> radios = ParseRadios(radio);

  const RoundTrip rt = MeasureRoundTrip(dds_options, round_trips);
  const double rt_ms = rt.median_us / 1000.0;
  std::printf("raw Fast DDS round trip (2 processes, reliable, profile %s): median %.0f us, "
              "mean %.0f us, p99 %.0f us\n",
              dds_options.profile_name.c_str(), rt.median_us, rt.mean_us, rt.p99_us);
  std::printf("floor of one lock-step step: its hops in series (fused 1, direct 1.5, relay 2 "
              "round trips) = %.2f / %.2f / %.2f ms\n",
              rt_ms, 1.5 * rt_ms, 2.0 * rt_ms);
  std::printf("launches: %d per fleet size and radio, interleaved; medians shown; = sim: every "
              "launch's forest digest equals the in-process episode's\n\n", repeat);
  // The first columns keep the order outside checks read (CONTRACT.md).
  std::printf("%7s %9s %9s %8s %14s %12s %7s %6s %6s %13s %13s\n", "agents", "steps/s",
              "ms/step", "x floor", "agent-steps/s", "discovery_s", "radio", "= sim", "load",
              "agent RSS MB", "server RSS MB");
  nlohmann::json rows = nlohmann::json::array();
  const std::string dir = std::filesystem::temp_directory_path() /
                          ("firefleet-bench-dds-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  int cell_index = 0;
  for (const int c : sizes) {
    CommonOptions world;
    world.world.agents = c;
    world.world.t_limit = t_limit;
    world.seed = seed;
    // The in-process episode every launch must equal.
    const std::unique_ptr<core::Policy> policy = core::MakePolicy(world.policy, world.model);
    const std::string sim_digest =
        core::RunEpisode(world.world, static_cast<std::uint64_t>(seed), policy.get()).forest_digest;
    struct Runs {
      std::vector<double> steps_per_s, discovery_s, load, agent_mb, server_mb;
      nlohmann::json last;  // the last launch's JSON (tau_final, rss_kb)
      bool equal = true;
    };
    std::vector<Runs> runs(radios.size());
    for (int rep = 0; rep < repeat; ++rep) {
      for (std::size_t ri = 0; ri < radios.size(); ++ri) {
        const std::string out = dir + "/launch_" + std::to_string(c) + "_" + radios[ri] + "_" +
                                std::to_string(rep) + ".json";
        world.json = out;
        CommonOptions launched = world;  // as launch's parser leaves it
        FinishWorldOptions(launched);
        LaunchOptions launch;
        launch.dds = dds_options;
        // A fresh domain per launch: no late sample of one run reaches the next.
        launch.dds.domain_id = dds_options.domain_id + 1 + (cell_index++ % 16);
        launch.radio = radios[ri];
        launch.quiet = true;
        launch.log_dir = dir + "/logs_" + std::to_string(c) + "_" + radios[ri];
        launch.discovery_server = discovery_server;
        std::fflush(stdout);
        const double load = LoadAverage();
        // launch prints its outcome on stdout: keep the table clean.
        const int saved = dup(STDOUT_FILENO);
        FILE* sink = std::fopen("/dev/null", "w");
        dup2(fileno(sink), STDOUT_FILENO);
        const int rc = RunLaunch(launched, launch);
        std::fflush(stdout);
        dup2(saved, STDOUT_FILENO);
        close(saved);
        std::fclose(sink);
        FIREFLEET_THROW_UNLESS(rc == 0, "bench-dds: launch with ", c, " agents (radio ",
                               radios[ri], ") failed (", rc, ")");
        std::ifstream in(out);
        const nlohmann::json r = nlohmann::json::parse(in);
        Runs& w = runs[ri];
        w.steps_per_s.push_back(r.at("tau_per_s").get<double>());
        w.discovery_s.push_back(r.at("discovery_s").get<double>());
        w.load.push_back(load);
        w.agent_mb.push_back(r.at("rss_kb").at("uav_agent_max").get<double>() / 1024.0);
        w.server_mb.push_back(r.at("rss_kb").value("fire_server", 0.0) / 1024.0);
        w.equal = w.equal && r.at("forest_digest").get<std::string>() == sim_digest;
        w.last = r;
        if (repeat > 1) {
          std::fprintf(stderr, "bench-dds: %d agents, %s, run %d/%d: %.1f steps/s\n", c,
                       radios[ri].c_str(), rep + 1, repeat, w.steps_per_s.back());
        }
      }
    }
    for (std::size_t ri = 0; ri < radios.size(); ++ri) {
      const Runs& w = runs[ri];
      const double steps_per_s = Median(w.steps_per_s);
      const double ms = steps_per_s > 0 ? 1000.0 / steps_per_s : 0.0;
      const double floor_ms = FloorRoundTrips(dds::ParseRadio(radios[ri])) * rt_ms;
      std::printf("%7d %9.1f %9.2f %8.1f %14.0f %12.2f %7s %6s %6.1f %13.1f %13.1f\n", c,
                  steps_per_s, ms, ms / floor_ms, steps_per_s * c, Median(w.discovery_s),
                  radios[ri].c_str(), w.equal ? "yes" : "NO", Median(w.load),
                  Median(w.agent_mb), Median(w.server_mb));
      std::fflush(stdout);
      rows.push_back({{"agents", c},
                      {"radio", radios[ri]},
                      {"steps_per_s", steps_per_s},
                      {"steps_per_s_runs", w.steps_per_s},
                      {"ms_per_step", ms},
                      {"floor_ms_per_step", floor_ms},
                      {"x_floor", ms / floor_ms},
                      {"agent_steps_per_s", steps_per_s * c},
                      {"tau_final", w.last.at("tau_final")},
                      {"discovery_s", Median(w.discovery_s)},
                      {"equals_sim", w.equal},
                      {"sim_digest", sim_digest},
                      {"load", Median(w.load)},
                      {"rss_kb", w.last.at("rss_kb")}});
    }
  }
  WriteJson({{"round_trip_us", {{"median", rt.median_us}, {"mean", rt.mean_us},
                                {"p99", rt.p99_us}}},
             {"profile", dds_options.profile_name},
             {"radios", radios},
             {"repeat", repeat},
             {"fleets", rows}},
            json);
  return 0;
}

}  // namespace firefleet::tools
