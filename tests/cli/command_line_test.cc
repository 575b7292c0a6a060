// The nodes' command lines: every field survives ToArgs then Parse, every option of a node's
// table is written by ToArgs, and the defaults are the ones the mains had.
#include "runtime/cli/log.h"
#include "runtime/cli/node_command_lines.h"
#include "runtime/core/check.h"
#include "tests/cli/world_option_cases.h"

#include <algorithm>
#include <fstream>
#include <functional>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace firefleet::cli {
namespace {

// One field set to a value other than its default.
template <typename X>
struct FieldCase {
  std::string name;
  std::function<void(X&)> set;
};

template <typename X>
std::vector<FieldCase<X>> DdsCases() {
  return {
      {"dds.domain_id", [](X& x) { x.dds.domain_id = 17; }},
      {"dds.profile_file", [](X& x) { x.dds.profile_file = "/tmp/profile with space.xml"; }},
      {"dds.profile_name", [](X& x) { x.dds.profile_name = "firefleet_ds_client"; }},
      {"dds.faults", [](X& x) { x.dds.faults = "loss=5,seed=3"; }},
      {"dds.secure", [](X& x) { x.dds.secure = true; }},
      {"dds.security_dir", [](X& x) { x.dds.security_dir = "/tmp/sec"; }},
      {"dds.discovery_server", [](X& x) { x.dds.discovery_server = "127.0.0.1:11901"; }},
      {"dds.ros2_names", [](X& x) { x.dds.ros2_names = true; }},
  };
}

// One case per row of the world-option table that fire_server takes (a row added to the table
// is a case here without an edit).
template <typename X>
std::vector<FieldCase<X>> WorldCases(unsigned mask) {
  std::vector<FieldCase<X>> cases;
  for (const WorldOption& row : WorldOptionTable()) {
    if ((row.needed_by & mask) == 0) continue;
    cases.push_back({std::string("world.") + row.key + (row.pair_index == 1 ? "_y" : ""),
                     [&row](X& x) { SetOptionText(row, x.world, OtherValue(row)); }});
  }
  return cases;
}

std::vector<FieldCase<FireServerCommandLine>> FireServerCases() {
  using X = FireServerCommandLine;
  std::vector<FieldCase<X>> cases = {
      {"episodes", [](X& x) { x.episodes = 3; }},
      {"radio", [](X& x) { x.radio = "direct"; }},
      {"radio_wait_ms", [](X& x) { x.radio_wait_ms = 850; }},
      {"tau_period_ms", [](X& x) { x.tau_period_ms = 30; }},
      {"command_timeout_ms", [](X& x) { x.command_timeout_ms = 5000; }},
      {"agent_timeout_ms", [](X& x) { x.agent_timeout_ms = 10000; }},
      {"join_timeout_ms", [](X& x) { x.join_timeout_ms = 1000; }},
      {"checkpoint", [](X& x) { x.checkpoint = "/tmp/w.ffwc"; }},
      {"progress", [](X& x) { x.progress = true; }},
      {"poses", [](X& x) { x.poses = "tracked"; }},
      {"arena", [](X& x) { x.arena = "/tmp/arena.ini"; }},
      {"arrival_timeout_s", [](X& x) { x.arrival_timeout_s = 2.0 / 3.0; }},
      {"events", [](X& x) { x.events = "/tmp/fire_server.events.jsonl"; }},
      {"log_level", [](X& x) { x.log_level = "warn"; }},
      {"wait_viewers", [](X& x) { x.wait_viewers = 2; }},
  };
  for (auto& c : WorldCases<X>(kServer)) cases.push_back(c);
  for (auto& c : DdsCases<X>()) cases.push_back(c);
  return cases;
}

std::vector<FieldCase<UavAgentCommandLine>> UavAgentCases() {
  using X = UavAgentCommandLine;
  std::vector<FieldCase<X>> cases = {
      {"id", [](X& x) { x.id = 7; }},
      {"radio", [](X& x) { x.radio = "direct"; }},
      {"beacon_wait_ms", [](X& x) { x.beacon_wait_ms = 40; }},
      {"peer_timeout_ms", [](X& x) { x.peer_timeout_ms = 12000; }},
      {"refill_wait_ms", [](X& x) { x.refill_wait_ms = 1000; }},
      {"station_timeout_ms", [](X& x) { x.station_timeout_ms = 3000; }},
      {"paced", [](X& x) { x.paced = true; }},
      {"resend_ms", [](X& x) { x.resend_ms = 400; }},
      {"join_timeout_ms", [](X& x) { x.join_timeout_ms = 120000; }},
      {"idle_timeout_ms", [](X& x) { x.idle_timeout_ms = 30000; }},
      {"verbose", [](X& x) { x.verbose = true; }},
      {"vehicle", [](X& x) { x.vehicle = "unicycle"; }},
      {"arena", [](X& x) { x.arena = "/tmp/arena.ini"; }},
      {"time_scale", [](X& x) { x.time_scale = 0.1; }},
      {"pose_wait_ms", [](X& x) { x.pose_wait_ms = 5; }},
      {"pose_noise", [](X& x) { x.pose_noise = 0.003; }},
      {"heading_noise", [](X& x) { x.heading_noise = 0.02; }},
      {"actuation_noise", [](X& x) { x.actuation_noise = 1e-7 / 3.0; }},
      {"noise_seed", [](X& x) { x.noise_seed = 18446744073709551615ULL; }},
      {"events", [](X& x) { x.events = "/tmp/uav_agent_7.events.jsonl"; }},
      {"log_level", [](X& x) { x.log_level = "warn"; }},
  };
  for (auto& c : WorldCases<X>(kAgent)) cases.push_back(c);
  for (auto& c : DdsCases<X>()) cases.push_back(c);
  return cases;
}

std::vector<FieldCase<BaseStationCommandLine>> BaseStationCases() {
  using X = BaseStationCommandLine;
  std::vector<FieldCase<X>> cases = {
      {"capacity", [](X& x) { x.capacity = 1; }},
      {"stock", [](X& x) { x.stock = 3; }},
      {"idle_timeout_ms", [](X& x) { x.idle_timeout_ms = 500; }},
      {"events", [](X& x) { x.events = "/tmp/base_station.events.jsonl"; }},
      {"log_level", [](X& x) { x.log_level = "warn"; }},
  };
  for (auto& c : WorldCases<X>(kStation)) cases.push_back(c);
  for (auto& c : DdsCases<X>()) cases.push_back(c);
  return cases;
}

// The struct a node's main starts from: its defaults (uav_agent: with the required --id).
template <typename X>
X Defaults() {
  X x;
  if constexpr (std::is_same_v<X, UavAgentCommandLine>) x.id = 0;
  return x;
}

template <typename X>
void ExpectEveryFieldRoundTrips(const std::vector<FieldCase<X>>& cases) {
  const X base = Defaults<X>();
  for (const FieldCase<X>& c : cases) {
    X x = base;
    c.set(x);
    // operator== sees the field, or the round trip below could not fail for it.
    EXPECT_FALSE(x == base) << c.name << " is not compared by operator==";
    EXPECT_TRUE(Parse<X>(ToArgs(x)) == x) << c.name << " does not survive ToArgs then Parse";
  }
}

template <typename X>
X AllFieldsSet(const std::vector<FieldCase<X>>& cases) {
  X x = Defaults<X>();
  for (const FieldCase<X>& c : cases) c.set(x);
  return x;
}

// Every option of the node's table appears in ToArgs of a struct with every field set: an
// option added to AddOptions but not to ToArgs (or not to the cases above) fails here.
template <typename X>
void ExpectEveryOptionIsWritten(const std::vector<FieldCase<X>>& cases) {
  X bound;
  po::options_description desc;
  AddOptions(desc, bound);
  const std::vector<std::string> args = ToArgs(AllFieldsSet(cases));
  for (const auto& option : desc.options()) {
    const std::string flag = "--" + option->long_name();
    EXPECT_NE(std::find(args.begin(), args.end(), flag), args.end()) << flag << " never written";
  }
}

TEST(FireServerCommandLine, EveryFieldSurvivesToArgsThenParse) {
  ExpectEveryFieldRoundTrips(FireServerCases());
}

TEST(FireServerCommandLine, AllFieldsAtOnceSurviveToArgsThenParse) {
  const FireServerCommandLine x = AllFieldsSet(FireServerCases());
  EXPECT_TRUE(Parse<FireServerCommandLine>(ToArgs(x)) == x);
}

TEST(FireServerCommandLine, EveryOptionOfTheTableIsWritten) {
  ExpectEveryOptionIsWritten(FireServerCases());
}

TEST(FireServerCommandLine, NoArgumentsGiveTheDefaults) {
  EXPECT_TRUE(Parse<FireServerCommandLine>({}) == FireServerCommandLine{});
}

TEST(UavAgentCommandLine, EveryFieldSurvivesToArgsThenParse) {
  ExpectEveryFieldRoundTrips(UavAgentCases());
}

TEST(UavAgentCommandLine, AllFieldsAtOnceSurviveToArgsThenParse) {
  const UavAgentCommandLine x = AllFieldsSet(UavAgentCases());
  EXPECT_TRUE(Parse<UavAgentCommandLine>(ToArgs(x)) == x);
}

TEST(UavAgentCommandLine, EveryOptionOfTheTableIsWritten) {
  ExpectEveryOptionIsWritten(UavAgentCases());
}

TEST(UavAgentCommandLine, OnlyTheIdGivesTheDefaults) {
  EXPECT_TRUE(Parse<UavAgentCommandLine>({"--id", "0"}) == Defaults<UavAgentCommandLine>());
}

TEST(UavAgentCommandLine, MissingIdIsAnError) {
  EXPECT_THROW(Parse<UavAgentCommandLine>({"--agents", "4"}), po::error);
}

TEST(BaseStationCommandLine, EveryFieldSurvivesToArgsThenParse) {
  ExpectEveryFieldRoundTrips(BaseStationCases());
}

TEST(BaseStationCommandLine, AllFieldsAtOnceSurviveToArgsThenParse) {
  const BaseStationCommandLine x = AllFieldsSet(BaseStationCases());
  EXPECT_TRUE(Parse<BaseStationCommandLine>(ToArgs(x)) == x);
}

TEST(BaseStationCommandLine, EveryOptionOfTheTableIsWritten) {
  ExpectEveryOptionIsWritten(BaseStationCases());
}

TEST(BaseStationCommandLine, NoArgumentsGiveTheDefaults) {
  EXPECT_TRUE(Parse<BaseStationCommandLine>({}) == BaseStationCommandLine{});
}

TEST(NodeCommandLines, UnknownOptionIsAnError) {
  EXPECT_THROW(Parse<BaseStationCommandLine>({"--no-such-option", "1"}), po::error);
  EXPECT_THROW(Parse<FireServerCommandLine>({"--beta", "high"}), po::error);
}

TEST(NodeCommandLines, ABadValueIsOneLineNamingTheOption) {
  try {
    Parse<FireServerCommandLine>({"--beta", "high"});
    FAIL() << "no error for --beta high";
  } catch (const po::error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("beta"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(NodeCommandLines, DoublesAreWrittenExactly) {
  FireServerCommandLine x;
  x.world.world.forest.beta = 0.95;
  const std::vector<std::string> args = ToArgs(x);
  const auto beta = std::find(args.begin(), args.end(), "--beta");
  ASSERT_NE(beta, args.end());
  ASSERT_NE(beta + 1, args.end());
  EXPECT_EQ(std::stod(*(beta + 1)), 0.95);
}

// What fire_server runs is what every agent gets: the world side of its command line, --bounds
// with the forest that places the frame included.
TEST(NodeCommandLines, AnAgentGetsTheWorldSideOfTheWorldOptions) {
  CommonOptions o;
  po::options_description desc;
  AddWorldOptions(desc, o);
  ParseArgs({"--agents", "4", "--forest", "10", "--u-limit", "2", "--capacity", "3", "--refill",
             "legacy", "--bounds", "rim", "--station-x", "2", "--station-y", "3", "--policy",
             "madqn", "--model", "/tmp/m.ffm"},
            desc);
  FinishWorldOptions(o);
  const UavAgentCommandLine a = Parse<UavAgentCommandLine>(ToArgs(AgentCommandLine(o, 3)));
  EXPECT_EQ(a.id, 3);
  EXPECT_EQ(a.world.world.agents, 4);
  EXPECT_EQ(a.world.world.forest.height, 10);
  EXPECT_EQ(a.world.world.u_limit, 2);
  EXPECT_EQ(a.world.world.capacity, 3);
  EXPECT_EQ(a.world.refill, "legacy");
  EXPECT_EQ(a.world.bounds, "rim");
  EXPECT_EQ(a.world.station_x, 2);
  EXPECT_EQ(a.world.station_y, 3);
  EXPECT_EQ(a.world.policy, "madqn");
  EXPECT_EQ(a.world.model, "/tmp/m.ffm");
  // And what the agent checks against fire_server's alert is the same.
  CommonOptions agent_world = a.world;
  FinishWorldOptions(agent_world);
  EXPECT_EQ(MatchText(agent_world), MatchText(o));
  EXPECT_EQ(o.world.bounds, core::Bounds::kRim);
}

TEST(NodeCommandLines, AnUnknownBoundsIsOneLineNamingTheOption) {
  CommonOptions o;
  po::options_description desc;
  AddWorldOptions(desc, o);
  ParseArgs({"--bounds", "foo"}, desc);
  try {
    FinishWorldOptions(o);
    FAIL() << "no error for --bounds foo";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("--bounds 'foo'"), std::string::npos) << what;
    EXPECT_NE(what.find("none, rim or forest"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(NodeCommandLines, ArgvStartsWithTheBinary) {
  const std::vector<std::string> argv = Argv("/bin/base_station", BaseStationCommandLine{});
  ASSERT_FALSE(argv.empty());
  EXPECT_EQ(argv.front(), "/bin/base_station");
  EXPECT_EQ(std::vector<std::string>(argv.begin() + 1, argv.end()),
            ToArgs(BaseStationCommandLine{}));
}

}  // namespace
}  // namespace firefleet::cli

namespace firefleet::cli {
namespace {

// argv of string literals for ParseCommandLine.
struct Argv {
  explicit Argv(std::vector<std::string> words) : words_(std::move(words)) {
    for (std::string& w : words_) ptrs_.push_back(w.data());
  }
  int argc() { return static_cast<int>(ptrs_.size()); }
  char** argv() { return ptrs_.data(); }

 private:
  std::vector<std::string> words_;
  std::vector<char*> ptrs_;
};

// `text` written to TempDir()/name, then read by `sim --config` into the world options.
CommonOptions ReadBackConfig(const std::string& name, const std::string& text) {
  const std::string file = ::testing::TempDir() + "/" + name;
  {
    std::ofstream out(file);
    out << text;
  }
  CommonOptions b;
  po::options_description db("sim options");
  AddWorldOptions(db, b);
  po::variables_map vb;
  Argv back({"sim", "--config", file});
  EXPECT_TRUE(ParseCommandLine(back.argc(), back.argv(), db, "usage", vb));
  return b;
}

// `--dump-config` output fed back through `--config` gives the same options (CONTRACT: the
// same forest_digest), doubles included to the last bit.
TEST(ConfigFile, ADumpedConfigurationReadsBackToTheSameOptions) {
  CommonOptions a;
  po::options_description da("sim options");
  AddWorldOptions(da, a);
  po::variables_map va;
  Argv args({"sim", "--agents", "7", "--beta", "0.91234567890123", "--starts", "uniform",
             "--seed", "3", "--forest", "20", "--refill", "legacy", "--capacity", "4", "--bounds",
             "forest"});
  ASSERT_TRUE(ParseCommandLine(args.argc(), args.argv(), da, "usage", va));
  const std::string dumped = DumpConfig(da, va);
  EXPECT_NE(dumped.find("beta = 0.912345678901"), std::string::npos) << dumped;

  const CommonOptions b = ReadBackConfig("firefleet-config-test.ini", dumped);
  EXPECT_TRUE(a == b);
  EXPECT_EQ(b.world.agents, 7);
  EXPECT_EQ(b.world.forest.beta, 0.91234567890123);
  EXPECT_EQ(b.starts, "uniform");
  EXPECT_EQ(b.bounds, "forest");
}

TEST(ConfigFile, TheCommandLineWinsAndUnknownKeysAreErrors) {
  const std::string file = ::testing::TempDir() + "/firefleet-config-test2.ini";
  {
    std::ofstream out(file);
    out << "agents = 9\nseed = 4\n";
  }
  CommonOptions o;
  po::options_description d("sim options");
  AddWorldOptions(d, o);
  po::variables_map v;
  Argv args({"sim", "--config", file, "--agents", "3"});
  ASSERT_TRUE(ParseCommandLine(args.argc(), args.argv(), d, "usage", v));
  EXPECT_EQ(o.world.agents, 3);
  EXPECT_EQ(o.seed, 4);
  {
    std::ofstream out(file);
    out << "agnets = 9\n";
  }
  CommonOptions p;
  po::options_description dp("sim options");
  AddWorldOptions(dp, p);
  po::variables_map vp;
  Argv bad({"sim", "--config", file});
  EXPECT_THROW(ParseCommandLine(bad.argc(), bad.argv(), dp, "usage", vp), Error);
}

}  // namespace
}  // namespace firefleet::cli

namespace firefleet::cli {
namespace {

// The `config` block of a JSON result, fed back through `--config RESULT.json`, gives the same
// options: every world option, doubles to the last bit, the seed and the station included.
TEST(ConfigFile, AJsonResultsConfigBlockReadsBackToTheSameOptions) {
  CommonOptions a;
  po::options_description da("sim options");
  AddWorldOptions(da, a);
  po::variables_map va;
  Argv args({"sim", "--agents", "6", "--p-spread", "0.31415926535897931", "--station-x", "9",
             "--station-y", "2", "--seed", "77", "--forest", "30", "--fires", "2", "--capacity",
             "5", "--refill", "never", "--t-limit", "40", "--policy", "madqn", "--bounds", "rim"});
  ASSERT_TRUE(ParseCommandLine(args.argc(), args.argv(), da, "usage", va));
  FinishWorldOptions(a);
  // A result as the commands write it: the outcome fields, then the config block.
  const nlohmann::json result = {{"f", 0.25}, {"forest_digest", "abc"}, {"config", WorldToJson(a)}};
  CommonOptions b = ReadBackConfig("firefleet-config-result.json", result.dump(2));
  FinishWorldOptions(b);
  EXPECT_TRUE(a == b);
  EXPECT_EQ(b.world.forest.p_spread, 0.31415926535897931);
  EXPECT_EQ(b.station_x, 9);
  EXPECT_EQ(b.station_y, 2);
  EXPECT_EQ(b.seed, 77);
  EXPECT_EQ(b.refill, "never");
  EXPECT_EQ(b.world.bounds, core::Bounds::kRim);
  EXPECT_EQ(WorldToJson(a).at("bounds"), "rim");
  EXPECT_EQ(WorldToJson(b), WorldToJson(a));
}

TEST(ConfigFile, BadJsonConfigurationsAreOneClearError) {
  for (const std::string& text :
       {std::string("{\"config\": {\"agents\": [1, {}]}}"), std::string("{\"agents\": "),
        std::string("{\"config\": {\"agnets\": 3}}"), std::string("{\"config\": 5}")}) {
    const std::string file = ::testing::TempDir() + "/firefleet-config-bad.json";
    try {
      ReadBackConfig("firefleet-config-bad.json", text);
      ADD_FAILURE() << "accepted " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("--config " + file), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace firefleet::cli

namespace firefleet::cli {
namespace {

// A node's log line: UTC time stamp to the millisecond, the level padded to 5, the message.
TEST(NodeLog, LinesCarryATimeStampAndTheLevel) {
  const std::string line = LogLine(LogLevel::kWarn, "fire_server: agent 3 silent");
  EXPECT_TRUE(std::regex_match(
      line, std::regex(R"(20\d\d-\d\d-\d\dT\d\d:\d\d:\d\d\.\d\d\dZ WARN  fire_server: agent 3 silent\n)")))
      << line;
  EXPECT_EQ(LogLine(LogLevel::kInfo, "x\n").substr(25), "INFO  x\n");
  EXPECT_EQ(LogLine(LogLevel::kError, "y").substr(25), "ERROR y\n");
}

TEST(NodeLog, TheLevelDropsTheLinesBelowIt) {
  SetLogLevel(ParseLogLevel("warn"));
  EXPECT_FALSE(LogEnabled(LogLevel::kDebug));
  EXPECT_FALSE(LogEnabled(LogLevel::kInfo));
  EXPECT_TRUE(LogEnabled(LogLevel::kWarn));
  EXPECT_TRUE(LogEnabled(LogLevel::kError));
  SetLogLevel(ParseLogLevel("debug"));
  EXPECT_TRUE(LogEnabled(LogLevel::kDebug));
  SetLogLevel(LogLevel::kInfo);
  EXPECT_THROW(ParseLogLevel("verbose"), Error);
}

// --log-level round-trips with every other field (the cases above); it is written back only when
// not the default.
TEST(NodeLog, DefaultLogLevelIsNotWritten) {
  const std::vector<std::string> plain = ToArgs(BaseStationCommandLine{});
  EXPECT_EQ(std::find(plain.begin(), plain.end(), "--log-level"), plain.end());
}

}  // namespace
}  // namespace firefleet::cli
