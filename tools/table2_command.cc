// firefleet table2: every cell of the paper's Table II (SPEC §4), evaluated here and printed
// beside the published numbers. Limited-capacity cells run with `refill: legacy`, as the paper's
// were made, and again with `refill: station` (no published number) as extra rows.
#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "runtime/core/check.h"
#include "runtime/core/learning/policy_factory.h"
#include "tools/commands.h"
#include "tools/world_options.h"

namespace firefleet::tools {
namespace {

struct Triple {
  double loss, limited, win;  // percent, as published
};

struct PaperCell {
  int experiment;
  int agents;
  int fires;
  int capacity;
  double p_spread;
  double beta;
  Triple heuristic;
  Triple madqn;
};

// Table II of Haksar & Schwager (IROS 2018), loss / limited / win in percent.
constexpr PaperCell kPaper[] = {
    {1, 10, 4, 0, 0.2763, 0.9048, {61.9, 0.2, 37.9}, {45.0, 0.0, 55.0}},
    {1, 50, 4, 0, 0.2763, 0.9048, {24.3, 22.0, 53.7}, {12.6, 4.3, 83.1}},
    {1, 100, 4, 0, 0.2763, 0.9048, {17.5, 23.6, 58.9}, {7.5, 4.9, 87.6}},
    {1, 10, 10, 0, 0.2763, 0.9048, {97.1, 0.2, 2.7}, {95.3, 0.2, 4.5}},
    {1, 50, 10, 0, 0.2763, 0.9048, {40.9, 32.0, 27.1}, {22.3, 10.5, 67.2}},
    {1, 100, 10, 0, 0.2763, 0.9048, {30.9, 38.9, 30.2}, {15.8, 11.3, 72.9}},
    {2, 10, 4, 10, 0.2763, 0.9048, {83.8, 0.0, 16.2}, {78.5, 0.3, 21.2}},
    {2, 50, 4, 10, 0.2763, 0.9048, {48.0, 3.4, 48.6}, {12.0, 5.3, 82.7}},
    {2, 100, 4, 10, 0.2763, 0.9048, {41.0, 4.3, 54.7}, {9.5, 4.7, 85.8}},
    {3, 10, 4, 10, 0.3, 0.92, {94.0, 0.0, 6.0}, {93.1, 0.0, 6.9}},
    {3, 50, 4, 10, 0.3, 0.92, {77.5, 0.0, 22.5}, {35.5, 5.6, 58.9}},
    {3, 100, 4, 10, 0.3, 0.92, {70.4, 1.1, 28.5}, {26.9, 8.6, 64.5}},
};

struct Row {
  const PaperCell* paper;
  core::RefillMode refill;
  bool has_paper;  // the published number applies to this row
};

nlohmann::json Fraction(std::optional<double> percent) {
  if (!percent) return nullptr;
  return *percent / 100.0;
}

}  // namespace

int RunTable2(int argc, char** argv) {
  int episodes = 1000;
  int threads = 0;
  long long seed = 0;
  std::string policy = "heuristic";
  std::string model;
  std::string json;
  CommonOptions world;  // the world options the cells do not set (u-limit, bounds, ...)
  bool skip_station = false;
  bool quiet = false;
  po::options_description desc("table2 options");
  // clang-format off
  desc.add_options()
      ("episodes,n", po::value(&episodes)->default_value(1000), "episodes per cell")
      ("policy", po::value(&policy)->default_value("heuristic"),
       "the policies, comma-separated (heuristic,madqn,central; both = heuristic,madqn)")
      ("model", po::value(&model), "MADQN model file (default: the shipped model)")
      ("seed", po::value(&seed)->default_value(0), "first seed of every cell")
      ("threads", po::value(&threads)->default_value(0), "worker threads (0 = one per core)")
      ("no-station-rows", po::bool_switch(&skip_station), "skip the extra refill: station rows")
      ("json", po::value(&json), "write the cells as JSON to FILE ('-' = stdout)");
  // clang-format on
  // Every other world option applies to every cell (the paper's: the defaults).
  AddWorldOptions(desc, world, kServer,
                  {"agents", "fires", "capacity", "refill", "p-spread", "beta", "policy", "model",
                   "seed", "json"});
  AddQuietOption(desc, quiet);
  po::variables_map vm;
  if (!ParseCommandLine(argc, argv, desc,
                        "usage: firefleet table2 [options]\n"
                        "Evaluates every cell of the paper's Table II and prints it beside the "
                        "published numbers.",
                        vm)) {
    return 0;
  }
  FIREFLEET_THROW_UNLESS(episodes >= 1, "--episodes must be >= 1, got ", episodes);
  FIREFLEET_THROW_UNLESS(seed >= 0, "--seed must be >= 0, got ", seed);
  FinishWorldOptions(world);
  const core::Bounds frame = world.world.bounds;
  std::vector<std::string> policies;
  for (std::size_t begin = 0; begin <= policy.size();) {
    const std::size_t end = std::min(policy.find(',', begin), policy.size());
    const std::string name = policy.substr(begin, end - begin);
    if (name == "both") {
      policies.insert(policies.end(), {"heuristic", "madqn"});
    } else {
      policies.push_back(name);
    }
    begin = end + 1;
  }
  std::vector<core::PolicyFactory> factories;
  for (const std::string& p : policies) factories.push_back(core::MakePolicyFactory(p, model));

  std::vector<Row> rows;
  for (const PaperCell& c : kPaper) {
    if (c.capacity == 0) {
      rows.push_back({&c, core::RefillMode::kStation, true});
    } else {
      rows.push_back({&c, core::RefillMode::kLegacy, true});
    }
  }
  if (!skip_station) {
    for (const PaperCell& c : kPaper) {
      if (c.capacity > 0) rows.push_back({&c, core::RefillMode::kStation, false});
    }
  }

  const int total = static_cast<int>(rows.size() * policies.size()) * episodes;
  Progress progress("table2", total, quiet);
  int finished = 0;
  nlohmann::json cells = nlohmann::json::array();
  std::printf("%-4s %6s %5s %4s %-8s %-9s | %-20s | %-20s\n", "exp", "agents", "fires", "cap",
              "refill", "policy", "ours loss/lim/win %", "paper loss/lim/win %");
  const double start = NowSeconds();
  for (const Row& row : rows) {
    const PaperCell& c = *row.paper;
    core::WorldConfig w = world.world;
    w.forest.p_spread = c.p_spread;
    w.forest.beta = c.beta;
    w.fires = c.fires;
    w.agents = c.agents;
    w.capacity = c.capacity;
    w.refill = row.refill;
    for (size_t p = 0; p < policies.size(); ++p) {
      const core::EvalSummary s = core::Evaluate(
          w, factories[p], static_cast<std::uint64_t>(seed), episodes, threads,
          [&](int done, int) { progress.Update(finished + done); });
      finished += episodes;
      std::optional<Triple> paper;
      if (row.has_paper && policies[p] == "heuristic") paper = c.heuristic;
      if (row.has_paper && policies[p] == "madqn") paper = c.madqn;
      char ours[64];
      std::snprintf(ours, sizeof(ours), "%5.1f /%5.1f /%5.1f", 100 * s.loss, 100 * s.limited,
                    100 * s.win);
      char theirs[64] = "      -";
      if (paper) {
        std::snprintf(theirs, sizeof(theirs), "%5.1f /%5.1f /%5.1f", paper->loss, paper->limited,
                      paper->win);
      }
      std::printf("%-4d %6d %5d %4d %-8s %-9s | %-20s | %-20s\n", c.experiment, c.agents,
                  c.fires, c.capacity, core::RefillModeName(row.refill), policies[p].c_str(),
                  ours, theirs);
      std::fflush(stdout);
      cells.push_back({{"experiment", c.experiment},
                       {"agents", c.agents},
                       {"fires", c.fires},
                       {"capacity", c.capacity},
                       {"refill", core::RefillModeName(row.refill)},
                       {"p_spread", c.p_spread},
                       {"beta", c.beta},
                       {"policy", policies[p]},
                       {"episodes", s.episodes},
                       {"loss", s.loss},
                       {"limited", s.limited},
                       {"win", s.win},
                       {"mean_f", s.mean_f},
                       {"wall_s", s.wall_s},
                       {"paper_loss", Fraction(paper ? std::optional(paper->loss) : std::nullopt)},
                       {"paper_limited",
                        Fraction(paper ? std::optional(paper->limited) : std::nullopt)},
                       {"paper_win", Fraction(paper ? std::optional(paper->win) : std::nullopt)}});
    }
  }
  progress.Finish();
  WriteJson({{"episodes", episodes}, {"seed", seed}, {"bounds", core::BoundsName(frame)},
             {"config", WorldToJson(world)}, {"wall_s", NowSeconds() - start}, {"cells", cells}},
            json);
  return 0;
}

}  // namespace firefleet::tools
