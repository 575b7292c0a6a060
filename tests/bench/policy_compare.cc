// Side-by-side evaluation of policies (heuristic, madqn, central) on world cells, for the
// measurements in docs/design.md "The central reference policy" until `table2 --policy` takes
// central. Prints loss / limited / win percent, mean f and wall time per cell and policy.
// Run: build/bin/policy_compare [episodes=200] [threads=2] [cell ...]
//   cells: t2-<experiment>-<agents>[-<fires>] of SPEC's Table II (e.g. t2-1-10, t2-1-50-10,
//   t2-2-10; limited cells with refill legacy), or wind-<V> (10 agents, 4 x 4, wind V m/s to +x),
//   or ign-<K> (10 agents, K ignitions of 4 x 4).
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "runtime/core/check.h"
#include "runtime/core/evaluator.h"
#include "runtime/core/learning/policy_factory.h"

namespace firefleet::core {
namespace {

WorldConfig CellConfig(const std::string& name) {
  WorldConfig w;
  int a = 0, b = 0, c = 0;
  if (std::sscanf(name.c_str(), "t2-%d-%d-%d", &a, &b, &c) >= 2) {
    w.agents = b;
    w.fires = c > 0 ? c : 4;
    if (a >= 2) {
      w.capacity = 10;
      w.refill = RefillMode::kLegacy;
    }
    if (a == 3) {
      w.forest.p_spread = 0.3;
      w.forest.beta = 0.92;
    }
    return w;
  }
  if (std::sscanf(name.c_str(), "wind-%d", &a) == 1) {
    w.forest.wind_speed = a;
    return w;
  }
  if (std::sscanf(name.c_str(), "ign-%d", &a) == 1) {
    w.ignitions = a;
    return w;
  }
  FIREFLEET_THROW("unknown cell '", name, "'");
}

int Main(int argc, char** argv) {
  const int episodes = argc > 1 ? std::atoi(argv[1]) : 200;
  const int threads = argc > 2 ? std::atoi(argv[2]) : 2;
  std::vector<std::string> cells;
  for (int i = 3; i < argc; ++i) cells.emplace_back(argv[i]);
  if (cells.empty()) cells = {"t2-1-10", "t2-1-50"};
  std::printf("%-12s %-10s %8s %8s %8s %8s %8s\n", "cell", "policy", "loss%", "lim%", "win%",
              "mean_f", "wall_s");
  for (const std::string& cell : cells) {
    const WorldConfig config = CellConfig(cell);
    for (const char* policy : {"heuristic", "madqn", "central"}) {
      const EvalSummary s = Evaluate(config, MakePolicyFactory(policy), 0, episodes, threads);
      std::printf("%-12s %-10s %8.1f %8.1f %8.1f %8.4f %8.1f\n", cell.c_str(), policy,
                  100 * s.loss, 100 * s.limited, 100 * s.win, s.mean_f, s.wall_s);
      std::fflush(stdout);
    }
  }
  return 0;
}

}  // namespace
}  // namespace firefleet::core

int main(int argc, char** argv) {
  try {
    return firefleet::core::Main(argc, argv);
  } catch (const firefleet::Error& e) {
    std::fprintf(stderr, "policy_compare: %s\n", e.what());
    return 1;
  }
}
