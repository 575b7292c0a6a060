// The world options, declared once. Each row of WorldOptionTable() names one option of the
// world (what `sim`, `fire_server`, `uav_agent`, `launch` and the Python environments share):
// its long name, its JSON/Python key, the field of CommonOptions it sets, its unit, its help,
// its choices and which processes need it. Its default is that field's value in a
// default-constructed CommonOptions, i.e. the core's (core::WorldConfig) for the world fields.
//
// From the table come the Boost.Program_options declarations (AddWorldOptions), the argv of
// every node (ToArgs with a NeededBy mask), operator==, the `config` block of a JSON result
// (WorldToJson), --dump-config and --config (through the option declarations), the agents'
// check that they run fire_server's world (MatchText) and Python's DEFAULTS and keywords
// (firefleet._core.world_options()). Adding a world option is: one row here, the core code that
// uses it, and a test (docs/design.md, "Adding a world option").
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>

#include "runtime/core/world.h"

namespace firefleet::cli {

namespace po = boost::program_options;

// The world options as typed on a command line (strings for enums and file names; checked and
// turned into `world` by FinishWorldOptions).
struct CommonOptions {
  core::WorldConfig world;
  std::string policy = "heuristic";  // none | heuristic | madqn
  std::string model;                 // madqn model file; empty = shipped default
  // The enums by name, their defaults the core's.
  std::string refill = core::RefillModeName(core::WorldConfig{}.refill);
  std::string starts = core::StartModeName(core::WorldConfig{}.start_mode);  // or FILE of "x y"
  std::string bounds = core::BoundsName(core::WorldConfig{}.bounds);
  int station_x = core::WorldConfig{}.station.x;  // agent frame
  int station_y = core::WorldConfig{}.station.y;
  long long seed = 0;
  std::string json;  // output file; "-" = stdout; empty = none
  // Files the world reads (FinishWorldOptions loads them into world.forest; "" = none), and the
  // terrain's scale (0 = the file's comment, else core's default).
  std::string terrain;
  double terrain_cell_m = 0.0;
  double terrain_level_m = 0.0;
  std::string fuel;

  // Equal when every option of the table is equal (world.forest.height, not .width, which
  // FinishWorldOptions derives; nothing of `world` that no option sets).
  bool operator==(const CommonOptions& other) const;
};

// Which processes need an option (bits of WorldOption::needed_by).
enum NeededBy : unsigned {
  kServer = 1u << 0,   // fire_server and every in-process command (sim, eval, table2, ...)
  kAgent = 1u << 1,    // uav_agent: it is on the agent's command line
  kStation = 1u << 2,  // base_station
  // Part of the world an agent must share with fire_server: fire_server sends these with the
  // fire alert (MatchText) and an agent that runs other values stops with one error.
  kMatch = 1u << 3,
  kPython = 1u << 4,   // an environment option of the Python package (DEFAULTS)
  kResult = 1u << 5,   // written to the `config` block of a JSON result
};

// Where a row's value lives: a function returning a reference to its field of CommonOptions.
template <typename T>
using FieldOf = T& (*)(CommonOptions&);
using OptionField =
    std::variant<FieldOf<int>, FieldOf<long long>, FieldOf<double>, FieldOf<std::string>>;

struct WorldOption {
  const char* name;  // the long option name: "u-limit"
  // The key in JSON configs and in Python: "u_limit". Two rows may share a key as a pair
  // (station-x / station-y are "station": [x, y]); `pair_index` is then 0 or 1.
  const char* key;
  int pair_index;
  OptionField field;
  const char* unit;  // "" when none
  const char* help;
  // The accepted values of a text option ("" ends nothing: an empty list accepts any text,
  // checked by FinishWorldOptions).
  std::vector<std::string> choices;
  unsigned needed_by;  // NeededBy bits
  // No default: written (ToArgs, JSON) only when set (--model, --json).
  bool optional = false;
};

// Every world option, in the order of --help.
std::span<const WorldOption> WorldOptionTable();
// The row named `name` ("u-limit"); nullptr when there is none.
const WorldOption* FindWorldOption(const std::string& name);

// The value of `row` in `o` as command-line text (doubles exactly).
std::string OptionText(const WorldOption& row, const CommonOptions& o);
// The value of `row` in `o` as JSON (a number for numbers).
nlohmann::json OptionJson(const WorldOption& row, const CommonOptions& o);
// Sets `row` of `o` from text; throws firefleet::Error "--NAME: ..." for a value of the wrong
// type.
void SetOptionText(const WorldOption& row, CommonOptions& o, const std::string& text);

// Adds the options of the rows whose needed_by has a bit of `mask`, bound to `out`, with the
// defaults of a default-constructed CommonOptions; `except` names rows to leave out (a command
// that sets them itself, as table2 its cells' agents and fires).
void AddWorldOptions(po::options_description& desc, CommonOptions& out, unsigned mask,
                     const std::vector<std::string>& except = {});

// The options of the rows in `mask` as argv words (every option written out, doubles exactly;
// optional ones only when set), so that parsing them gives back `o`'s values.
std::vector<std::string> ToArgs(const CommonOptions& o, unsigned mask);

// Throws firefleet::Error "unknown --NAME 'x' (expected a, b or c)" for the first row with
// choices whose value in `o` is none of them.
void CheckChoices(const CommonOptions& o);

// "agents=10 capacity=0 forest=50 ..." for the kMatch rows: what fire_server sends its agents
// and each agent compares with its own (FirstMismatch).
std::string MatchText(const CommonOptions& o);
// "" when `theirs` (fire_server's MatchText) equals ours; else one line naming the first option
// that differs, both values and where they come from, e.g.
// "fire_server runs --u-limit 4, this agent --u-limit 6".
std::string FirstMismatch(const std::string& theirs, const std::string& ours);

// `v` as text that parses back to the same double ("%.17g"; std::to_string keeps 6 decimals).
std::string ExactText(double v);
// The shortest text that parses back to `v` (for help and Python: 0.2763, not 0.27629999...).
std::string ShortText(double v);

}  // namespace firefleet::cli
