// The full-information reference policy "central" (runtime/core/central_policy.h): legal moves
// under the agents' own rules, and better than the heuristic.
#include <gtest/gtest.h>

#include <cmath>

#include "runtime/core/central_policy.h"
#include "runtime/core/check.h"
#include "runtime/core/evaluator.h"
#include "runtime/core/learning/policy_factory.h"
#include "tests/core/test_util.h"

namespace firefleet::core {
namespace {

// Steps one episode as RunEpisode does and checks every step: moves allowed by the frame, each
// agent moved at most one cell or flew to the station, tanks within [0, capacity]. Returns the
// result (for a digest comparison with RunEpisode).
EpisodeResult CheckedEpisode(const WorldConfig& config, std::uint64_t seed) {
  CentralPolicy policy;
  Simulation sim(config, seed);
  MoveChooser chooser;
  std::vector<Move> moves;
  while (!sim.Done()) {
    const std::vector<Observation>& obs = sim.Sense(policy.needs_interval_memory());
    const std::vector<Vec2i> before(sim.world().poses().begin(), sim.world().poses().end());
    policy.SeeWorld(sim.world());
    chooser.Choose(obs, policy, moves);
    for (size_t k = 0; k < moves.size(); ++k) {
      EXPECT_TRUE(obs[k].allowed & (1u << Index(moves[k]))) << "agent " << k << " tau "
                                                            << sim.world().tau();
    }
    const std::vector<Decision> decisions = sim.Commit(moves);
    sim.Apply({});
    for (size_t k = 0; k < moves.size(); ++k) {
      const Vec2i now = sim.world().pose(static_cast<int>(k));
      if (decisions[k].to_station) {
        EXPECT_EQ(now, config.station);
      } else {
        EXPECT_EQ(now, before[k] + Delta(decisions[k].move));
      }
      const AgentBrain& brain = sim.brains()[k];
      if (config.capacity > 0) {
        EXPECT_GE(brain.tank(), 0);
        EXPECT_LE(brain.tank(), config.capacity);
      }
      EXPECT_TRUE(config.AllowedFrame().Contains(now) || decisions[k].to_station);
    }
  }
  return sim.Result();
}

TEST(CentralPolicy, MovesObeyMotionCapacityAndRefillRules) {
  WorldConfig limited;
  limited.capacity = 10;
  limited.refill = RefillMode::kStation;
  WorldConfig bounded = testing::HardwareWorld(2, Bounds::kForest);
  WorldConfig wind;
  wind.forest.wind_speed = 6.0;
  wind.forest.wind_direction = 200.0;
  wind.ignitions = 2;
  wind.capacity = 5;
  wind.refill = RefillMode::kNever;
  CentralPolicy policy;
  for (const WorldConfig& config : {limited, bounded, wind}) {
    for (std::uint64_t seed = 0; seed < 5; ++seed) {
      const EpisodeResult checked = CheckedEpisode(config, seed);
      EXPECT_EQ(checked.forest_digest, RunEpisode(config, seed, &policy).forest_digest);
      EXPECT_GT(checked.drops, 0);
    }
  }
}

TEST(CentralPolicy, ActWithoutTheWorldIsAnError) {
  std::unique_ptr<Policy> policy = MakePolicy("central");
  EXPECT_TRUE(policy->reads_world());
  Observation o;
  Move m;
  EXPECT_THROW(policy->Act({&o, 1}, {&m, 1}), Error);
}

// 200 episodes each on the paper's hardest 10-agent cell (10 x 10 fire): mean f of central
// exceeds the heuristic's by more than 5 standard errors of the difference.
TEST(CentralPolicy, BeatsTheHeuristic) {
  WorldConfig config;
  config.fires = 10;
  const EvalSummary heuristic = Evaluate(config, MakePolicyFactory("heuristic"), 0, 200, 2);
  const EvalSummary central = Evaluate(config, MakePolicyFactory("central"), 0, 200, 2);
  auto variance = [](const EvalSummary& s) {
    double v = 0.0;
    for (const EpisodeResult& r : s.results) v += (r.f - s.mean_f) * (r.f - s.mean_f);
    return v / (s.results.size() - 1);
  };
  const double se = std::sqrt((variance(heuristic) + variance(central)) / 200);
  EXPECT_GT(central.mean_f - heuristic.mean_f, 5 * se)
      << "central " << central.mean_f << ", heuristic " << heuristic.mean_f;
  EXPECT_GT(central.win, heuristic.win);
}

}  // namespace
}  // namespace firefleet::core
