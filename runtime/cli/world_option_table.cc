#include "runtime/cli/world_option_table.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <tuple>

#include "runtime/core/check.h"

namespace firefleet::cli {

namespace {

// The processes of an option of the world that every side must agree on.
constexpr unsigned kShared = kServer | kAgent | kMatch | kPython | kResult;
// An option only the world (fire_server, the in-process commands, Python) reads.
constexpr unsigned kWorld = kServer | kPython | kResult;

// One row. The lambdas say which field of CommonOptions the option sets.
// clang-format off
const std::vector<WorldOption>& Rows() {
  static const std::vector<WorldOption> rows = {
      {"forest", "forest", -1,
       FieldOf<int>([](CommonOptions& o) -> int& { return o.world.forest.height; }),
       "cells", "forest side N (N x N lattice)", {}, kShared},
      {"fires", "fires", -1, FieldOf<int>([](CommonOptions& o) -> int& { return o.world.fires; }),
       "cells", "initial fire: centred F x F block", {}, kWorld},
      {"ignitions", "ignitions", -1,
       FieldOf<int>([](CommonOptions& o) -> int& { return o.world.ignitions; }),
       "", "initial F x F blocks: 1 = the centred one, K > 1 = K apart at seeded places", {},
       kWorld},
      {"agents", "agents", -1,
       FieldOf<int>([](CommonOptions& o) -> int& { return o.world.agents; }),
       "", "number of UAVs C", {}, kShared},
      {"policy", "policy", -1,
       FieldOf<std::string>([](CommonOptions& o) -> std::string& { return o.policy; }),
       "", "the agents' policy (central: in-process only)",
       {"none", "heuristic", "madqn", "central"}, kServer | kAgent | kResult},
      {"model", "model", -1,
       FieldOf<std::string>([](CommonOptions& o) -> std::string& { return o.model; }),
       "", "MADQN model file (default: the shipped model)", {}, kServer | kAgent | kResult, true},
      {"capacity", "capacity", -1,
       FieldOf<int>([](CommonOptions& o) -> int& { return o.world.capacity; }),
       "units", "retardant capacity d (0 = unlimited)", {}, kShared},
      {"refill", "refill", -1,
       FieldOf<std::string>([](CommonOptions& o) -> std::string& { return o.refill; }),
       "", "empty tanks", {"station", "never", "legacy"}, kShared},
      {"p-spread", "p_spread", -1,
       FieldOf<double>([](CommonOptions& o) -> double& { return o.world.forest.p_spread; }),
       "", "P(one burning neighbour ignites a healthy tree)", {}, kWorld},
      {"beta", "beta", -1,
       FieldOf<double>([](CommonOptions& o) -> double& { return o.world.forest.beta; }),
       "", "P(a burning tree keeps burning)", {}, kWorld},
      {"delta-beta", "delta_beta", -1,
       FieldOf<double>([](CommonOptions& o) -> double& { return o.world.forest.delta_beta; }),
       "", "reduction of beta by retardant", {}, kWorld},
      {"wind-speed", "wind_speed", -1,
       FieldOf<double>([](CommonOptions& o) -> double& { return o.world.forest.wind_speed; }),
       "m/s", "wind speed V (0 = none; Alexandridis et al. 2008)", {}, kShared},
      {"wind-direction", "wind_direction", -1,
       FieldOf<double>([](CommonOptions& o) -> double& { return o.world.forest.wind_direction; }),
       "deg", "where the wind blows to: 0 = +x, 90 = +y (agent frame), counter-clockwise", {},
       kShared},
      {"terrain", "terrain", -1,
       FieldOf<std::string>([](CommonOptions& o) -> std::string& { return o.terrain; }),
       "", "elevation map FILE (.pgm or .csv, deploy/terrains; default flat)", {}, kWorld, true},
      {"terrain-cell", "terrain_cell", -1,
       FieldOf<double>([](CommonOptions& o) -> double& { return o.terrain_cell_m; }),
       "m", "side of a cell for --terrain (0 = the file's, else 10 m)", {}, kWorld},
      {"terrain-level", "terrain_level", -1,
       FieldOf<double>([](CommonOptions& o) -> double& { return o.terrain_level_m; }),
       "m", "metres per grey level of a .pgm --terrain (0 = the file's, else 1 m)", {}, kWorld},
      {"fuel", "fuel", -1,
       FieldOf<std::string>([](CommonOptions& o) -> std::string& { return o.fuel; }),
       "", "per-cell beta FILE (.csv, values in [0, 1]; default --beta everywhere)", {}, kWorld,
       true},
      {"u-limit", "u_limit", -1,
       FieldOf<int>([](CommonOptions& o) -> int& { return o.world.u_limit; }),
       "steps", "agent steps per model update", {}, kShared},
      {"station-x", "station", 0,
       FieldOf<int>([](CommonOptions& o) -> int& { return o.station_x; }),
       "cells", "base station x (agent frame)", {}, kShared | kStation},
      {"station-y", "station", 1,
       FieldOf<int>([](CommonOptions& o) -> int& { return o.station_y; }),
       "cells", "base station y (agent frame)", {}, kShared | kStation},
      {"t-limit", "t_limit", -1,
       FieldOf<int>([](CommonOptions& o) -> int& { return o.world.t_limit; }),
       "updates", "stop after this many model updates (0 = when no tree burns)", {}, kWorld},
      {"starts", "starts", -1,
       FieldOf<std::string>([](CommonOptions& o) -> std::string& { return o.starts; }),
       "", "agent starts: reference (SPEC, for 50 x 50) | uniform (on the forest) | FILE of "
       "'x y' lines (agent frame, one per agent)", {}, kWorld},
      {"bounds", "bounds", -1,
       FieldOf<std::string>([](CommonOptions& o) -> std::string& { return o.bounds; }),
       "", "where agents may go: none (anywhere, SPEC), rim (the forest and its one-cell rim) or "
       "forest (the forest cells); a move that would leave is replaced by the best allowed one",
       {"none", "rim", "forest"}, kShared},
      {"seed", "seed", -1,
       FieldOf<long long>([](CommonOptions& o) -> long long& { return o.seed; }),
       "", "world seed S", {}, kServer | kResult},
      {"json", "json", -1,
       FieldOf<std::string>([](CommonOptions& o) -> std::string& { return o.json; }),
       "", "write the result as JSON to FILE ('-' = stdout)", {}, kServer, true},
  };
  return rows;
}
// clang-format on

// "a, b or c".
std::string ChoiceList(const std::vector<std::string>& choices) {
  std::string out;
  for (std::size_t i = 0; i < choices.size(); ++i) {
    if (i > 0) out += i + 1 == choices.size() ? " or " : ", ";
    out += choices[i];
  }
  return out;
}

// The help line of a row: its text, its choices as "a | b | c" (the form the bash completion
// reads, deploy/completion/firefleet) and its unit.
std::string HelpOf(const WorldOption& row) {
  std::string help = row.help;
  for (std::size_t i = 0; i < row.choices.size(); ++i) {
    help += (i == 0 ? ": " : " | ") + row.choices[i];
  }
  if (*row.unit != '\0') help += std::string(" [") + row.unit + "]";
  return help;
}

// The defaults of every row: a default-constructed CommonOptions.
CommonOptions& DefaultOptions() {
  static CommonOptions defaults;
  return defaults;
}

template <typename T>
std::string TextOf(const T& v) {
  if constexpr (std::is_same_v<T, std::string>) {
    return v;
  } else if constexpr (std::is_same_v<T, double>) {
    return ExactText(v);
  } else {
    return std::to_string(v);
  }
}

}  // namespace

std::span<const WorldOption> WorldOptionTable() { return Rows(); }

const WorldOption* FindWorldOption(const std::string& name) {
  for (const WorldOption& row : Rows()) {
    if (name == row.name) return &row;
  }
  return nullptr;
}

std::string ExactText(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string ShortText(double v) {
  char buf[40];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

std::string OptionText(const WorldOption& row, const CommonOptions& o) {
  CommonOptions& x = const_cast<CommonOptions&>(o);  // the accessors only read here
  return std::visit([&](auto field) { return TextOf(field(x)); }, row.field);
}

nlohmann::json OptionJson(const WorldOption& row, const CommonOptions& o) {
  CommonOptions& x = const_cast<CommonOptions&>(o);  // the accessors only read here
  return std::visit([&](auto field) { return nlohmann::json(field(x)); }, row.field);
}

void SetOptionText(const WorldOption& row, CommonOptions& o, const std::string& text) {
  std::visit(
      [&](auto field) {
        using T = std::decay_t<decltype(field(o))>;
        if constexpr (std::is_same_v<T, std::string>) {
          field(o) = text;
        } else {
          std::istringstream in(text);
          T v{};
          in >> v;
          FIREFLEET_THROW_UNLESS(!in.fail() && in.eof(), "--", row.name, ": '", text,
                                 "' is not ", std::is_same_v<T, double> ? "a number" : "an integer");
          field(o) = v;
        }
      },
      row.field);
}

void AddWorldOptions(po::options_description& desc, CommonOptions& out, unsigned mask,
                     const std::vector<std::string>& except) {
  for (const WorldOption& row : Rows()) {
    if ((row.needed_by & mask) == 0) continue;
    if (std::find(except.begin(), except.end(), row.name) != except.end()) continue;
    const std::string help = HelpOf(row);
    std::visit(
        [&](auto field) {
          auto* value = po::value(&field(out));
          if (!row.optional) {
            const auto& d = field(DefaultOptions());
            using T = std::decay_t<decltype(d)>;
            if constexpr (std::is_same_v<T, double>) {
              value->default_value(d, ShortText(d));
            } else {
              value->default_value(d);
            }
          }
          desc.add_options()(row.name, value, help.c_str());
        },
        row.field);
  }
}

std::vector<std::string> ToArgs(const CommonOptions& o, unsigned mask) {
  std::vector<std::string> args;
  for (const WorldOption& row : Rows()) {
    if ((row.needed_by & mask) == 0) continue;
    const std::string text = OptionText(row, o);
    if (row.optional && text.empty()) continue;
    args.insert(args.end(), {std::string("--") + row.name, text});
  }
  return args;
}

bool CommonOptions::operator==(const CommonOptions& other) const {
  for (const WorldOption& row : Rows()) {
    if (OptionText(row, *this) != OptionText(row, other)) return false;
  }
  return true;
}

void CheckChoices(const CommonOptions& o) {
  for (const WorldOption& row : Rows()) {
    if (row.choices.empty()) continue;
    const std::string value = OptionText(row, o);
    if (std::find(row.choices.begin(), row.choices.end(), value) != row.choices.end()) continue;
    FIREFLEET_THROW("unknown --", row.name, " '", value, "' (expected ", ChoiceList(row.choices),
                    ")");
  }
}

std::string MatchText(const CommonOptions& o) {
  std::string out;
  for (const WorldOption& row : Rows()) {
    if ((row.needed_by & kMatch) == 0) continue;
    if (!out.empty()) out += ' ';
    out += std::string(row.name) + "=" + OptionText(row, o);
  }
  return out;
}

std::string FirstMismatch(const std::string& theirs, const std::string& ours) {
  if (theirs == ours) return "";
  // name=value words, in table order on both sides (the same build) or not (another version).
  auto words = [](const std::string& text) {
    std::vector<std::pair<std::string, std::string>> out;
    std::istringstream in(text);
    std::string word;
    while (in >> word) {
      const std::size_t eq = word.find('=');
      if (eq == std::string::npos) continue;
      out.emplace_back(word.substr(0, eq), word.substr(eq + 1));
    }
    return out;
  };
  const auto their_words = words(theirs);
  for (const auto& [name, mine] : words(ours)) {
    std::string value = "(nothing: an older fire_server?)";
    for (const auto& [n, v] : their_words) {
      if (n == name) value = "--" + n + " " + v;
    }
    if (value != "--" + name + " " + mine) {
      return "fire_server runs " + value + ", this agent --" + name + " " + mine;
    }
  }
  return "fire_server's world '" + theirs + "' is not this agent's '" + ours + "'";
}

}  // namespace firefleet::cli
