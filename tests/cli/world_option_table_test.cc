// The world-option table: every row sets a field of its own, reaches every process whose
// NeededBy bit it has (and no other), is in the JSON config block and --dump-config, and reads
// back; its defaults are the core's. These tests walk the table, so a row added to it is checked
// without a line here (docs/design.md, "Adding a world option").
#include "runtime/cli/node_command_lines.h"
#include "runtime/cli/world_option_table.h"
#include "tests/cli/world_option_cases.h"
#include "runtime/core/check.h"

#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace firefleet::cli {
namespace {

// Defaults with `row` moved to OtherValue.
CommonOptions WithOther(const WorldOption& row) {
  CommonOptions o;
  SetOptionText(row, o, OtherValue(row));
  return o;
}

// The value of `name` in argv, or "" when it is not there.
std::string ArgValue(const std::vector<std::string>& args, const std::string& name) {
  const auto it = std::find(args.begin(), args.end(), "--" + name);
  return it == args.end() || it + 1 == args.end() ? "" : *(it + 1);
}

TEST(WorldOptionTable, NamesAreUniqueAndEveryRowHasAFieldOfItsOwn) {
  const CommonOptions defaults;
  for (const WorldOption& row : WorldOptionTable()) {
    EXPECT_EQ(FindWorldOption(row.name), &row) << row.name << " is not found or not unique";
    const CommonOptions o = WithOther(row);
    EXPECT_EQ(OptionText(row, o), OtherValue(row)) << row.name;
    for (const WorldOption& other : WorldOptionTable()) {
      if (&other == &row) continue;
      EXPECT_EQ(OptionText(other, o), OptionText(other, defaults))
          << "setting --" << row.name << " changed --" << other.name;
    }
    EXPECT_FALSE(o == defaults) << row.name << " is not compared by operator==";
  }
}

// The defaults of the command lines are a default-constructed CommonOptions, whose world is the
// core's WorldConfig: the default u-limit is written once, in the core.
TEST(WorldOptionTable, TheDefaultsAreTheCoresOwn) {
  const FireServerCommandLine parsed = Parse<FireServerCommandLine>({});
  for (const WorldOption& row : WorldOptionTable()) {
    EXPECT_EQ(OptionText(row, parsed.world), OptionText(row, CommonOptions{})) << row.name;
  }
  const core::WorldConfig core_defaults;
  EXPECT_EQ(parsed.world.world.u_limit, core_defaults.u_limit);
  EXPECT_EQ(parsed.world.world.forest.height, core_defaults.forest.height);
  EXPECT_EQ(parsed.world.world.forest.p_spread, core_defaults.forest.p_spread);
  EXPECT_EQ(parsed.world.world.agents, core_defaults.agents);
  EXPECT_EQ(parsed.world.station_x, core_defaults.station.x);
}

// Each row is on the command line of exactly the processes its bits name, with its value.
TEST(WorldOptionTable, EveryRowReachesTheProcessesThatNeedItAndNoOther) {
  for (const WorldOption& row : WorldOptionTable()) {
    const CommonOptions o = WithOther(row);
    const std::string want = OptionText(row, o);
    FireServerCommandLine server;
    server.world = o;
    const FireServerCommandLine s = Parse<FireServerCommandLine>(ToArgs(server));
    EXPECT_EQ(OptionText(row, s.world), (row.needed_by & kServer) ? want : OptionText(row, {}))
        << "fire_server --" << row.name;

    const std::vector<std::string> agent_args = ToArgs(AgentCommandLine(o, 0));
    EXPECT_EQ(ArgValue(agent_args, row.name), (row.needed_by & kAgent) ? want : "")
        << "uav_agent --" << row.name;
    if (row.needed_by & kAgent) {
      EXPECT_EQ(OptionText(row, Parse<UavAgentCommandLine>(agent_args).world), want)
          << "uav_agent --" << row.name;
    }
    // (base_station has a --capacity of its own, the units of a refill: compare its world.)
    const BaseStationCommandLine station =
        Parse<BaseStationCommandLine>(ToArgs(StationCommandLine(o)));
    EXPECT_EQ(OptionText(row, station.world),
              (row.needed_by & kStation) ? want : OptionText(row, {}))
        << "base_station --" << row.name;
  }
}

// Every kResult row is in the JSON `config` block, and --config RESULT.json reads it back;
// every kServer row is in --dump-config.
TEST(WorldOptionTable, EveryRowIsInTheJsonConfigAndInDumpConfig) {
  CommonOptions all;
  for (const WorldOption& row : WorldOptionTable()) SetOptionText(row, all, OtherValue(row));
  const nlohmann::json config = WorldToJson(all);
  const std::string ini = ConfigTextOfJson(config);
  CommonOptions back;
  po::options_description desc;
  AddWorldOptions(desc, back);
  po::variables_map vm;
  std::istringstream in(ini);
  po::store(po::parse_config_file(in, desc, false), vm);
  po::notify(vm);
  for (const WorldOption& row : WorldOptionTable()) {
    if (row.needed_by & kResult) {
      EXPECT_TRUE(config.contains(row.key)) << row.key << " is not in the config block";
      EXPECT_EQ(OptionText(row, back), OptionText(row, all)) << row.name << " does not read back";
    } else {
      EXPECT_FALSE(config.contains(row.key)) << row.key << " is in the config block";
    }
  }
  // --dump-config of the same options.
  po::variables_map parsed;
  CommonOptions dumped;
  po::options_description dump_desc;
  AddWorldOptions(dump_desc, dumped);
  po::store(po::command_line_parser(ToArgs(all)).options(dump_desc).run(), parsed);
  const std::string text = DumpConfig(dump_desc, parsed);
  for (const WorldOption& row : WorldOptionTable()) {
    if ((row.needed_by & kServer) == 0) continue;
    EXPECT_NE(text.find(std::string(row.name) + " = " + OptionText(row, all) + "\n"),
              std::string::npos)
        << row.name << " is not in --dump-config:\n"
        << text;
  }
}

TEST(WorldOptionTable, TheMatchTextHasTheMatchRowsAndAMismatchNamesTheFirstDifference) {
  CommonOptions server;
  CommonOptions agent;
  const std::string text = MatchText(server);
  for (const WorldOption& row : WorldOptionTable()) {
    const bool in_text = text.find(std::string(row.name) + "=") != std::string::npos;
    EXPECT_EQ(in_text, (row.needed_by & kMatch) != 0) << row.name;
    // An option the agents must share is one the agents get.
    if (row.needed_by & kMatch) EXPECT_TRUE(row.needed_by & kAgent) << row.name;
  }
  EXPECT_EQ(FirstMismatch(MatchText(server), MatchText(agent)), "");
  agent.world.u_limit = 4;
  agent.bounds = "rim";
  EXPECT_EQ(FirstMismatch(MatchText(server), MatchText(agent)),
            "fire_server runs --u-limit 6, this agent --u-limit 4");
  EXPECT_NE(FirstMismatch("", MatchText(agent)).find("an older fire_server"), std::string::npos);
  // Options the agents do not need (the seed, the forest's probabilities) may differ.
  CommonOptions other_seed;
  other_seed.seed = 9;
  other_seed.world.forest.beta = 0.5;
  EXPECT_EQ(FirstMismatch(MatchText(server), MatchText(other_seed)), "");
}

TEST(WorldOptionTable, AValueOfTheWrongTypeIsOneErrorNamingTheOption) {
  CommonOptions o;
  const WorldOption* row = FindWorldOption("u-limit");
  ASSERT_NE(row, nullptr);
  try {
    SetOptionText(*row, o, "six");
    FAIL() << "accepted 'six'";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "--u-limit: 'six' is not an integer");
  }
  EXPECT_THROW(SetOptionText(*FindWorldOption("beta"), o, "0.5x"), Error);
  SetOptionText(*FindWorldOption("beta"), o, "0.1");
  EXPECT_EQ(o.world.forest.beta, 0.1);
}

TEST(WorldOptionTable, AChoiceOutsideTheTableIsOneErrorListingTheChoices) {
  for (const WorldOption& row : WorldOptionTable()) {
    if (row.choices.empty()) continue;
    CommonOptions o;
    SetOptionText(row, o, "nonsense");
    try {
      FinishWorldOptions(o);
      ADD_FAILURE() << "accepted --" << row.name << " nonsense";
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("--" + std::string(row.name) + " 'nonsense'"), std::string::npos)
          << what;
      EXPECT_NE(what.find(row.choices.back()), std::string::npos) << what;
    }
    // And every choice the table lists is accepted.
    for (const std::string& c : row.choices) {
      CommonOptions ok;
      SetOptionText(row, ok, c);
      if (std::string(row.name) == "policy" && c == "madqn") ok.world.agents = 2;
      EXPECT_NO_THROW(FinishWorldOptions(ok)) << "--" << row.name << " " << c;
    }
  }
}

TEST(WorldOptionTable, ShortTextIsTheShortestExactText) {
  EXPECT_EQ(ShortText(0.2763), "0.2763");
  EXPECT_EQ(ShortText(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(ShortText(6.0), "6");
  for (const double v : {1.0 / 3.0, 0.54289, 1e-300, 123456.789}) {
    EXPECT_EQ(std::stod(ShortText(v)), v);
    EXPECT_LE(ShortText(v).size(), ExactText(v).size());
  }
}

}  // namespace
}  // namespace firefleet::cli
