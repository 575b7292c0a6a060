// The MADQN policy: batched answers equal one-by-one answers, features, the factory, the
// shipped model.
#include "runtime/core/learning/madqn_policy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>

#include "runtime/core/check.h"
#include "runtime/core/learning/float_env.h"
#include "runtime/core/learning/policy_factory.h"
#include "runtime/core/evaluator.h"
#include "runtime/core/simulator.h"
#include "tests/core/test_util.h"

namespace firefleet::learning {
namespace {

std::shared_ptr<const QModel> RandomModel(FeatureLayout layout, std::uint64_t seed) {
  auto m = std::make_shared<QModel>();
  m->layout = layout;
  m->net = Mlp({FeatureSize(layout, 3, 3), 16, 16, 9});
  core::Rng rng(seed);
  m->net.Initialize(rng);
  return m;
}

// Observations of a real mid-episode step (50 agents around a 10 x 10 fire).
std::vector<core::Observation> SomeObservations() {
  core::WorldConfig wc;
  wc.agents = 50;
  wc.fires = 10;
  core::Simulation sim(wc, 9);
  core::HeuristicPolicy h;
  core::MoveChooser chooser;
  std::vector<core::Move> moves;
  for (int step = 0; step < 60; ++step) {
    chooser.Choose(sim.Sense(), h, moves);
    sim.Act(moves);
  }
  return sim.Sense();
}

TEST(MadqnPolicy, BatchedActEqualsOneAtATime) {
  for (const FeatureLayout layout :
       {FeatureLayout::kPaper, FeatureLayout::kExtended, FeatureLayout::kExtendedTank,
        FeatureLayout::kExtendedWind}) {
    MadqnPolicy policy(RandomModel(layout, 4));
    const std::vector<core::Observation> obs = SomeObservations();
    std::vector<core::Move> batched(obs.size());
    policy.Act(obs, batched);
    const MatrixXf q_batch = policy.last_q_values();
    for (size_t i = 0; i < obs.size(); ++i) {
      core::Move single;
      policy.Act(std::span(&obs[i], 1), std::span(&single, 1));
      EXPECT_EQ(single, batched[i]) << "agent " << i;
      EXPECT_NEAR((policy.last_q_values().col(0) - q_batch.col(i)).cwiseAbs().maxCoeff(), 0.0f,
                  1e-5f);
    }
  }
}

TEST(MadqnPolicy, TakesTheArgmaxOfTheNetwork) {
  // A network whose output ignores the input and prefers "down" (index 7).
  auto m = std::make_shared<QModel>();
  m->net = Mlp({14, 4, 9});
  m->net.bias(1)(7) = 1.0f;
  m->net.bias(1)(2) = 0.5f;
  MadqnPolicy policy(m);
  const std::vector<core::Observation> obs = SomeObservations();
  std::vector<core::Move> moves(obs.size());
  policy.Act(obs, moves);
  for (const core::Move mv : moves) EXPECT_EQ(mv, core::Move::kDown);
  const float q[9] = {0, 3, 1, 3, 0, 0, 0, 0, 0};
  EXPECT_EQ(ArgMax(q, 9), 1);  // ties go to the lower index
}

TEST(MadqnPolicy, RejectsAnotherCameraSize) {
  MadqnPolicy policy(RandomModel(FeatureLayout::kPaper, 1));
  std::vector<core::Observation> obs = SomeObservations();
  obs.resize(1);
  obs[0].image.h = 5;
  obs[0].image.w = 5;
  core::Move out;
  EXPECT_THROW(policy.Act(obs, std::span(&out, 1)), Error);
}

TEST(ExtendedFeatures, EncodeImageNeighbourAndHeuristic) {
  const std::vector<core::Observation> obs = SomeObservations();
  std::vector<float> f(FeatureSize(FeatureLayout::kExtended, 3, 3));
  for (const core::Observation& o : obs) {
    WriteFeatures(FeatureLayout::kExtended, o, f);
    for (int i = 0; i < 9; ++i) {
      EXPECT_EQ(f[i], o.image.pixels[i] == core::Tree::kOnFire ? 1.0f : 0.0f);
      EXPECT_EQ(f[9 + i], o.image.pixels[i] == core::Tree::kBurnt ? 1.0f : 0.0f);
    }
    EXPECT_EQ(f[20], core::MustYield(o) ? 1.0f : 0.0f);
    ASSERT_TRUE(o.nearest.has_value());
    EXPECT_FLOAT_EQ(f[23], std::clamp((o.nearest->p.x - o.p.x) / 2.0f, -1.0f, 1.0f));
    EXPECT_FLOAT_EQ(f[24], std::clamp((o.nearest->p.y - o.p.y) / 2.0f, -1.0f, 1.0f));
    int hot = -1;
    for (int m = 0; m < 9; ++m) {
      if (f[26 + m] == 1.0f) hot = m;
    }
    EXPECT_EQ(hot, core::Index(core::HeuristicMove(o)));
  }
  std::vector<float> paper(14);
  std::vector<float> core_paper(14);
  WriteFeatures(FeatureLayout::kPaper, obs[0], paper);
  core::MakeFeatures(obs[0], core_paper);
  EXPECT_EQ(paper, core_paper);
}

TEST(ExtendedTankFeatures, AreTheExtendedOnesPlusTheOwnTank) {
  const std::vector<core::Observation> obs = SomeObservations();
  EXPECT_EQ(FeatureSize(FeatureLayout::kExtendedTank, 3, 3), 37);
  std::vector<float> ext(35);
  std::vector<float> tank(37);
  for (core::Observation o : obs) {
    WriteFeatures(FeatureLayout::kExtended, o, ext);
    // Unlimited tank (what the simulation reports without a capacity).
    EXPECT_EQ(o.tank, -1);
    EXPECT_EQ(o.capacity, 0);
    WriteFeatures(FeatureLayout::kExtendedTank, o, tank);
    EXPECT_TRUE(std::equal(ext.begin(), ext.end(), tank.begin()));
    EXPECT_EQ(tank[35], 0.0f);
    EXPECT_EQ(tank[36], 1.0f);
    // A finite tank: limited flag and the fraction left.
    o.capacity = 10;
    o.tank = 3;
    WriteFeatures(FeatureLayout::kExtendedTank, o, tank);
    EXPECT_TRUE(std::equal(ext.begin(), ext.end(), tank.begin()));
    EXPECT_EQ(tank[35], 1.0f);
    EXPECT_FLOAT_EQ(tank[36], 0.3f);
    // A legacy tank driven negative is unlimited for the rest of the episode.
    o.tank = -1;
    WriteFeatures(FeatureLayout::kExtendedTank, o, tank);
    EXPECT_EQ(tank[35], 0.0f);
    EXPECT_EQ(tank[36], 1.0f);
  }
  EXPECT_EQ(ParseFeatureLayout("extended-tank"), FeatureLayout::kExtendedTank);
  EXPECT_STREQ(FeatureLayoutName(FeatureLayout::kExtendedTank), "extended-tank");
  EXPECT_TRUE(IsKnownFeatureLayout(3));
  EXPECT_FALSE(IsKnownFeatureLayout(5));
}

TEST(ExtendedWindFeatures, AreTheExtendedOnesPlusTheWindTheAgentWasTold) {
  EXPECT_EQ(FeatureSize(FeatureLayout::kExtendedWind, 3, 3), 37);
  // The same mid-episode step with and without wind in the world's options: every observation
  // carries the wind vector (V cos theta, V sin theta), and the other layouts never read it.
  const std::vector<core::Observation> calm = SomeObservations();
  core::WorldConfig wc;
  wc.agents = 3;
  wc.forest.wind_speed = 8.0;
  wc.forest.wind_direction = 90.0;  // towards +y
  core::Simulation sim(wc, 9);
  for (const core::Observation& o : sim.Sense()) {
    EXPECT_NEAR(o.wind.x, 0.0, 1e-12);
    EXPECT_DOUBLE_EQ(o.wind.y, 8.0);
  }
  std::vector<float> ext(35);
  std::vector<float> wind(37);
  std::vector<float> paper(14);
  std::vector<float> tank(37);
  for (core::Observation o : calm) {
    EXPECT_EQ(o.wind.x, 0.0);
    EXPECT_EQ(o.wind.y, 0.0);
    WriteFeatures(FeatureLayout::kExtended, o, ext);
    WriteFeatures(FeatureLayout::kExtendedWind, o, wind);
    EXPECT_TRUE(std::equal(ext.begin(), ext.end(), wind.begin()));
    EXPECT_EQ(wind[35], 0.0f);
    EXPECT_EQ(wind[36], 0.0f);
    std::vector<float> paper_calm(14);
    std::vector<float> tank_calm(37);
    WriteFeatures(FeatureLayout::kPaper, o, paper_calm);
    WriteFeatures(FeatureLayout::kExtendedTank, o, tank_calm);
    // 3 m/s blowing to 30 degrees (agent frame).
    o.wind = core::WindVector(3.0, 30.0);
    WriteFeatures(FeatureLayout::kExtendedWind, o, wind);
    EXPECT_TRUE(std::equal(ext.begin(), ext.end(), wind.begin()));
    EXPECT_FLOAT_EQ(wind[35], static_cast<float>(0.3 * std::cos(std::numbers::pi / 6.0)));
    EXPECT_FLOAT_EQ(wind[36], 0.15f);
    // Bit for bit the same features in every older layout.
    std::vector<float> ext_wind(35);
    WriteFeatures(FeatureLayout::kExtended, o, ext_wind);
    WriteFeatures(FeatureLayout::kPaper, o, paper);
    WriteFeatures(FeatureLayout::kExtendedTank, o, tank);
    EXPECT_EQ(ext_wind, ext);
    EXPECT_EQ(paper, paper_calm);
    EXPECT_EQ(tank, tank_calm);
  }
  EXPECT_EQ(core::WindVector(0.0, 123.0).x, 0.0);
  EXPECT_EQ(core::WindVector(0.0, 123.0).y, 0.0);
  EXPECT_DOUBLE_EQ(core::WindVector(5.0, 0.0).x, 5.0);
  EXPECT_EQ(ParseFeatureLayout("extended-wind"), FeatureLayout::kExtendedWind);
  EXPECT_STREQ(FeatureLayoutName(FeatureLayout::kExtendedWind), "extended-wind");
  EXPECT_TRUE(IsKnownFeatureLayout(4));
}

// A capacity-10, legacy-refill world of `agents` agents (Table II, experiment 2).
core::WorldConfig LegacyCapacityWorld(int agents) {
  core::WorldConfig wc;
  wc.agents = agents;
  wc.capacity = 10;
  wc.refill = core::RefillMode::kLegacy;
  return wc;
}

TEST(ExtendedTankFeatures, SimulationReportsTheOwnTank) {
  const core::WorldConfig wc = LegacyCapacityWorld(20);
  core::Simulation sim(wc, 3);
  core::HeuristicPolicy h;
  core::MoveChooser chooser;
  std::vector<core::Move> moves;
  bool saw_partial = false;
  for (int step = 0; step < 400 && !sim.Done(); ++step) {
    const std::vector<core::Observation>& obs = sim.Sense();
    for (size_t k = 0; k < obs.size(); ++k) {
      const core::AgentBrain& b = sim.brains()[k];
      EXPECT_EQ(obs[k].capacity, 10);
      EXPECT_EQ(obs[k].tank, b.unlimited() ? -1 : b.tank());
      EXPECT_LE(obs[k].tank, 10);
      if (obs[k].tank > 0 && obs[k].tank < 10) saw_partial = true;
    }
    chooser.Choose(obs, h, moves);
    sim.Act(moves);
  }
  EXPECT_TRUE(saw_partial);
}

// An observation at (10, 10) with the given image codes (row-major, top row first).
core::Observation ObsWithImage(const char* codes) {
  core::Observation o;
  o.p = {10, 10};
  o.q_fire = {25.5, 25.5};
  o.memory = true;
  for (int i = 0; i < 9; ++i) o.image.pixels[i] = static_cast<core::Tree>(codes[i] - '0');
  return o;
}

TEST(TankEconomyRule, ExcludesKnownTreatedTreesOnlyWithAFiniteTank) {
  constexpr std::uint32_t kAll = 0x1ff;
  // Own cell and the cell above burn; the nearest agent stands on the cell above.
  core::Observation o = ObsWithImage("010" "210" "000");
  o.nearest = core::Beacon{3, {10, 11}};
  EXPECT_EQ(TankEconomyAllows(o), kAll);  // unlimited: everything allowed
  o.capacity = 10;
  o.tank = 4;
  const std::uint32_t allowed = TankEconomyAllows(o);
  EXPECT_FALSE(allowed >> core::Index(core::Move::kStay) & 1u);
  EXPECT_FALSE(allowed >> core::Index(core::Move::kUp) & 1u);
  EXPECT_EQ(allowed | (1u << core::Index(core::Move::kStay)) | (1u << core::Index(core::Move::kUp)),
            kAll);
  // A burning tree with nobody on it stays allowed; a burnt or healthy one under the neighbour too.
  o.nearest = core::Beacon{3, {9, 10}};  // on the burnt cell to the left
  EXPECT_EQ(TankEconomyAllows(o), kAll & ~(1u << core::Index(core::Move::kStay)));
  // A legacy tank driven negative is unlimited.
  o.tank = -1;
  EXPECT_EQ(TankEconomyAllows(o), kAll);
  // The agent that must yield (higher id) also leaves burning trees next to its neighbour.
  core::Observation y = ObsWithImage("011" "210" "001");
  y.capacity = 10;
  y.tank = 2;
  y.nearest = core::Beacon{3, {10, 11}};  // above
  y.id = 1;                                // does not yield: up-right stays allowed
  const std::uint32_t up = 1u << core::Index(core::Move::kUp);
  const std::uint32_t stay = 1u << core::Index(core::Move::kStay);
  const std::uint32_t up_right = 1u << core::Index(core::Move::kUpRight);
  EXPECT_EQ(TankEconomyAllows(y), kAll & ~up & ~stay);
  y.id = 7;                                // yields: up-right (next to the neighbour) excluded,
  EXPECT_EQ(TankEconomyAllows(y), kAll & ~up & ~stay & ~up_right);  // down-right (2 away) not

  // ChooseMove takes the best allowed Q-value; argmax ignores the rule.
  o.tank = 4;
  o.nearest = core::Beacon{3, {10, 11}};
  float q[9] = {0, 5, 0, 0, 4, 0, 0, 0, 3};  // up 5, stay 4, down-right 3
  EXPECT_EQ(ChooseMove(ActionRule::kArgmax, o, q), core::Index(core::Move::kUp));
  EXPECT_EQ(ChooseMove(ActionRule::kTankEconomy, o, q), core::Index(core::Move::kDownRight));
  o.tank = -1;
  EXPECT_EQ(ChooseMove(ActionRule::kTankEconomy, o, q), core::Index(core::Move::kUp));
}

TEST(TankEconomyRule, PolicyAppliesTheModelsRule) {
  // A network that always prefers "stay" (index 4): with the rule, a limited agent on a burning
  // tree moves instead; with argmax it stays.
  auto m = std::make_shared<QModel>();
  m->layout = FeatureLayout::kExtendedTank;
  m->net = Mlp({37, 4, 9});
  m->net.bias(1)(4) = 2.0f;
  m->net.bias(1)(1) = 1.0f;
  core::Observation o = ObsWithImage("000" "010" "000");
  o.capacity = 10;
  o.tank = 5;
  core::Move out;
  MadqnPolicy plain(m);
  plain.Act(std::span(&o, 1), std::span(&out, 1));
  EXPECT_EQ(out, core::Move::kStay);
  m->action_rule = ActionRule::kTankEconomy;
  MadqnPolicy economy(m);
  economy.Act(std::span(&o, 1), std::span(&out, 1));
  EXPECT_EQ(out, core::Move::kUp);
}

TEST(BeaconEconomyRule, ExcludesRememberedTreatedTreesAndYieldsOnlyWithAFiniteTank) {
  constexpr std::uint32_t kAll = 0x1ff;
  const auto bit = [](core::Move m) { return 1u << core::Index(m); };
  // Own cell, the cell above and the cell to the right burn; the memory says the cell above and
  // the burnt cell to the left were stood on in this interval, the own cell was not (an update
  // came since this agent arrived, so staying treats it again).
  core::Observation o = ObsWithImage("010" "211" "000");
  o.treated = static_cast<std::uint16_t>(bit(core::Move::kUp) | bit(core::Move::kLeft));
  EXPECT_EQ(BeaconEconomyAllows(o), kAll & ~bit(core::Move::kUp));  // left is burnt: allowed
  o.capacity = 10;
  o.tank = 3;
  EXPECT_EQ(BeaconEconomyAllows(o), kAll & ~bit(core::Move::kUp));
  o.treated |= static_cast<std::uint16_t>(bit(core::Move::kStay));
  EXPECT_EQ(BeaconEconomyAllows(o), kAll & ~bit(core::Move::kUp) & ~bit(core::Move::kStay));
  // The yield part is tank-economy's and only with a finite tank: the higher id leaves burning
  // trees next to its neighbour.
  o.treated = 0;
  o.nearest = core::Beacon{3, {12, 11}};  // two right, one up: next to the right cell only
  o.id = 1;
  EXPECT_EQ(BeaconEconomyAllows(o), kAll);
  o.id = 7;
  EXPECT_EQ(BeaconEconomyAllows(o), kAll & ~bit(core::Move::kRight));
  o.tank = -1;  // legacy tank driven negative: unlimited, no yield
  EXPECT_EQ(BeaconEconomyAllows(o), kAll);
}

TEST(BeaconEconomyRule, KeepsTheNetworksMoveUnlessExcludedThenPrefersAnUntreatedFire) {
  const auto idx = [](core::Move m) { return core::Index(m); };
  // Burning: own cell, up, right. Treated: up.
  core::Observation o = ObsWithImage("010" "011" "000");
  o.treated = static_cast<std::uint16_t>(1u << idx(core::Move::kUp));
  float q[9] = {0, 9, 0, 8, 1, 2, 0, 0, 0};  // up 9 (treated), left 8 (healthy), right 2, stay 1
  // Unlimited tank: up is excluded; the best untreated burning target (right) beats left.
  EXPECT_EQ(ChooseMove(ActionRule::kBeaconEconomy, o, q), idx(core::Move::kRight));
  EXPECT_EQ(ChooseMove(ActionRule::kArgmax, o, q), idx(core::Move::kUp));
  EXPECT_EQ(ChooseMove(ActionRule::kTankEconomy, o, q), idx(core::Move::kUp));  // unlimited
  // Allowed argmax: kept.
  q[3] = 10;
  EXPECT_EQ(ChooseMove(ActionRule::kBeaconEconomy, o, q), idx(core::Move::kLeft));
  q[3] = 8;
  // No untreated burning target left: the best allowed move (left).
  o.treated = static_cast<std::uint16_t>((1u << idx(core::Move::kUp)) |
                                         (1u << idx(core::Move::kRight)) |
                                         (1u << idx(core::Move::kStay)));
  EXPECT_EQ(ChooseMove(ActionRule::kBeaconEconomy, o, q), idx(core::Move::kLeft));
  // Every target burning and treated: everything is excluded, so the network's move.
  core::Observation all = ObsWithImage("111" "111" "111");
  all.treated = 0x1ff;
  EXPECT_EQ(ChooseMove(ActionRule::kBeaconEconomy, all, q), idx(core::Move::kUp));
}

TEST(FireFirstRule, TakesTheBestUntreatedBurningTreeElseBeaconEconomysMove) {
  const auto idx = [](core::Move m) { return core::Index(m); };
  // Burning: own cell, up, right. Treated: up.
  core::Observation o = ObsWithImage("010" "011" "000");
  o.treated = static_cast<std::uint16_t>(1u << idx(core::Move::kUp));
  float q[9] = {0, 9, 0, 10, 1, 2, 0, 0, 0};  // left 10 (healthy), up 9 (treated), right 2, stay 1
  // beacon-economy keeps the allowed argmax (left, a healthy tree); fire-first takes the best
  // untreated burning tree (right beats staying on the own burning tree).
  EXPECT_EQ(ChooseMove(ActionRule::kBeaconEconomy, o, q), idx(core::Move::kLeft));
  EXPECT_EQ(ChooseMove(ActionRule::kFireFirst, o, q), idx(core::Move::kRight));
  q[4] = 3;
  EXPECT_EQ(ChooseMove(ActionRule::kFireFirst, o, q), idx(core::Move::kStay));
  // Every burning target treated: beacon-economy's move (the allowed argmax, left).
  o.treated = static_cast<std::uint16_t>((1u << idx(core::Move::kUp)) |
                                         (1u << idx(core::Move::kRight)) |
                                         (1u << idx(core::Move::kStay)));
  EXPECT_EQ(ChooseMove(ActionRule::kFireFirst, o, q), idx(core::Move::kLeft));
  // No fire in sight: the argmax.
  const core::Observation calm = ObsWithImage("000" "000" "000");
  EXPECT_EQ(ChooseMove(ActionRule::kFireFirst, calm, q), idx(core::Move::kLeft));
  // The yield part, whatever the tank (beacon-economy applies it only to a finite one): the
  // higher id leaves the burning tree next to its nearest neighbour, the lower id does not.
  o.treated = 0;
  o.id = 7;
  o.nearest = core::Beacon{3, {12, 11}};  // next to the right cell only
  q[4] = 1;
  q[1] = 0;  // burning: up 0, stay 1, right 2
  EXPECT_EQ(FireFirstAllows(o), 0x1ffu & ~(1u << idx(core::Move::kRight)));
  EXPECT_EQ(BeaconEconomyAllows(o), 0x1ffu);
  EXPECT_EQ(ChooseMove(ActionRule::kFireFirst, o, q), idx(core::Move::kStay));
  o.capacity = 10;
  o.tank = 5;
  EXPECT_EQ(ChooseMove(ActionRule::kFireFirst, o, q), idx(core::Move::kStay));
  o.id = 1;
  EXPECT_EQ(ChooseMove(ActionRule::kFireFirst, o, q), idx(core::Move::kRight));
}

TEST(BeaconEconomyRule, SimulatorNeverMarksATreeWithoutRetardant) {
  // Soundness of the interval memory built from all beacons: whenever a burning target's bit is
  // set, the world really holds retardant on it (a dump there would be wasted). With legacy
  // refill every agent that stands on a burning tree has dumped on it. Also: the memory is empty
  // right after each model update, and it does mark trees. With u_limit 3 too: the simulation
  // gives its brains the world's interval (a brain assuming 6 would keep stale cells).
  for (const int u_limit : {6, 3}) {
    core::WorldConfig wc = LegacyCapacityWorld(50);
    wc.u_limit = u_limit;
    core::Simulation sim(wc, 11);
    core::HeuristicPolicy h;
    core::MoveChooser chooser;
    std::vector<core::Move> moves;
    int marked_burning = 0;
    for (int step = 0; step < 240 && !sim.Done(); ++step) {
      const std::vector<core::Observation>& obs = sim.Sense();
      for (const core::Observation& o : obs) {
        ASSERT_EQ(o.tau, sim.world().tau());
        if (o.tau % wc.u_limit == 0) {
          EXPECT_EQ(o.treated, 0) << "tau " << o.tau;
        }
        for (int m = 0; m < core::kNumMoves; ++m) {
          const core::Vec2i d = core::Delta(static_cast<core::Move>(m));
          if (!(o.treated >> m & 1u) || o.image.AtOffset(d.x, d.y) != core::Tree::kOnFire) continue;
          const core::Cell c = core::AgentFrameToCell(wc.forest.height, o.p + d);
          ASSERT_TRUE(sim.world().forest().HasRetardant(c.row, c.col))
              << "agent " << o.id << " tau " << o.tau << " move " << m;
          ++marked_burning;
        }
      }
      chooser.Choose(obs, h, moves);
      sim.Act(moves);
    }
    EXPECT_GT(marked_burning, 100) << "u_limit " << u_limit;
  }
}

TEST(MadqnPolicy, FactoryLoadsTheFileOnceAndSharesIt) {
  const std::string path = ::testing::TempDir() + "/factory.ffm";
  QModel m;
  m.net = Mlp({14, 8, 9});
  core::Rng rng(2);
  m.net.Initialize(rng);
  SaveModel(path, m);
  const core::PolicyFactory factory = core::MakePolicyFactory("madqn", path);
  std::remove(path.c_str());  // copies must not need the file any more
  auto a = factory();
  auto b = factory();
  EXPECT_EQ(a->name(), "madqn");
  const auto* pa = dynamic_cast<const MadqnPolicy*>(a.get());
  const auto* pb = dynamic_cast<const MadqnPolicy*>(b.get());
  ASSERT_NE(pa, nullptr);
  ASSERT_NE(pb, nullptr);
  EXPECT_EQ(&pa->model(), &pb->model());
  EXPECT_THROW(core::MakePolicyFactory("madqn", path), Error);
}

TEST(MadqnPolicy, ShippedDefaultModelLoads) {
  const core::PolicyFactory factory = core::MakePolicyFactory("madqn", "");
  auto policy = factory();
  const auto* p = dynamic_cast<const MadqnPolicy*>(policy.get());
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->model().net.output_size(), 9);
  // Small enough to ship in the repository (a few MB at most).
  EXPECT_LT(p->model().net.num_params() * 4, 4 * 1024 * 1024);
}

TEST(MadqnPolicy, ShippedModelSpendsALimitedTankBetterThanTheHeuristic) {
  // Statistical: 50 agents, capacity 10, legacy refill (Table II, experiment 2), 120 episodes on
  // seeds far from the evaluation seeds. Over 1,000 episodes the shipped model wins 86.8%
  // there and the heuristic 32.7% (docs/results.md); 120 episodes put the two about 10 standard
  // errors apart, so a margin of 30 points (4.5 below) fails only if the model or its rule is
  // broken.
  const core::WorldConfig wc = LegacyCapacityWorld(50);
  const core::EvalSummary madqn =
      core::Evaluate(wc, core::MakePolicyFactory("madqn", ""), 700'000'000, 120, 2);
  const core::EvalSummary heuristic =
      core::Evaluate(wc, core::MakePolicyFactory("heuristic", ""), 700'000'000, 120, 2);
  EXPECT_GT(madqn.win, heuristic.win + 0.30) << "madqn " << madqn.win << " heuristic " << heuristic.win;
  const auto factory = core::MakePolicyFactory("madqn", "");
  auto policy = factory();
  EXPECT_EQ(dynamic_cast<const MadqnPolicy&>(*policy).model().action_rule,
            ActionRule::kBeaconEconomy);
}

TEST(MadqnPolicy, ShippedNetworkWinsMoreWithTheBeaconMemoryThanWithTheNearestBeaconOnly) {
  // Statistical, the same network under two rules on the same 120 held-out episodes of the
  // 50-agent capacity-10 legacy cell: beacon-economy (the interval memory of all heard beacons)
  // against tank-economy (the nearest beacon only). On 500 held-out episodes (seeds from
  // 2,000,000,000) the shipped network wins 89.2% against 75.0% (the previous one 89.6% against
  // 76.2%, docs/results.md); with 120 episodes a margin of 5 points is about 2 standard errors
  // below that difference.
  const core::WorldConfig wc = LegacyCapacityWorld(50);
  auto beacon = std::make_shared<const QModel>(LoadModel(DefaultModelPath()));
  auto tank = std::make_shared<QModel>(*beacon);
  tank->action_rule = ActionRule::kTankEconomy;
  const auto factory = [](std::shared_ptr<const QModel> m) -> core::PolicyFactory {
    return [m] { return std::make_unique<MadqnPolicy>(m); };
  };
  const core::EvalSummary with_memory = core::Evaluate(wc, factory(beacon), 710'000'000, 120, 2);
  const core::EvalSummary nearest_only = core::Evaluate(wc, factory(tank), 710'000'000, 120, 2);
  EXPECT_GT(with_memory.win, nearest_only.win + 0.05)
      << "beacon-economy " << with_memory.win << " tank-economy " << nearest_only.win;
}

std::string WindModelPath() { return std::string(FIREFLEET_SOURCE_ROOT) + "/models/madqn_wind.ffm"; }

TEST(MadqnPolicy, ShippedWindModelRecordsItsTrainingAndReadsTheWind) {
  const auto model = std::make_shared<const QModel>(LoadModel(WindModelPath()));
  EXPECT_EQ(model->layout, FeatureLayout::kExtendedWind);
  EXPECT_EQ(model->net.input_size(), 37);
  EXPECT_EQ(model->action_rule, ActionRule::kFireFirst);
  for (const char* line : {"\nalgo = madqn-plus\n", "\nwind_speeds = 0,3,8\n",
                           "\naction_rule = fire-first\n",
                           "\nrandom_wind_direction = true\n", "\nignitions = 1,3\n",
                           "\nfeatures = extended-wind\n", "\nselected = run "}) {
    EXPECT_NE(model->notes.find(line), std::string::npos) << line << " not in the notes:\n"
                                                          << model->notes;
  }
  // The same observations with and without the wind they were told: other Q-values.
  MadqnPolicy policy(model);
  std::vector<core::Observation> obs = SomeObservations();
  std::vector<core::Move> moves(obs.size());
  policy.Act(obs, moves);
  const MatrixXf calm = policy.last_q_values();
  for (core::Observation& o : obs) o.wind = core::WindVector(8.0, 0.0);
  policy.Act(obs, moves);
  EXPECT_GT((policy.last_q_values() - calm).cwiseAbs().maxCoeff(), 1e-3f);
}

TEST(MadqnPolicy, ShippedWindModelBeatsTheHeuristicInThePapersTenAgentCell) {
  // Statistical: 10 agents, 4 x 4 fire, calm, 200 episodes on seeds far from the evaluation
  // seeds. Over 1,000 episodes (seeds 0..999, docs/results.md) the wind model wins 81.9 % there
  // and the heuristic 34.2 %; with 200 episodes the standard error of the difference is about
  // 4.4 points, so a margin of 25 points fails only if the model, its rule or its features are
  // broken.
  core::WorldConfig wc;
  wc.agents = 10;
  const auto model = std::make_shared<const QModel>(LoadModel(WindModelPath()));
  const core::PolicyFactory madqn = [model] { return std::make_unique<MadqnPolicy>(model); };
  const core::EvalSummary m = core::Evaluate(wc, madqn, 730'000'000, 200, 2);
  const core::EvalSummary h =
      core::Evaluate(wc, core::MakePolicyFactory("heuristic", ""), 730'000'000, 200, 2);
  EXPECT_GT(m.win, h.win + 0.25) << "wind model " << m.win << " heuristic " << h.win;
}

using core::testing::HardwareWorld;

std::string RobotariumModelPath() {
  return std::string(FIREFLEET_SOURCE_ROOT) + "/models/madqn_robotarium.ffm";
}

TEST(MadqnPolicy, ShippedRobotariumModelRecordsTheHardwareConfiguration) {
  const QModel m = LoadModel(RobotariumModelPath());
  EXPECT_EQ(m.action_rule, ActionRule::kFireFirst);
  EXPECT_EQ(m.layout, FeatureLayout::kExtended);
  for (const char* line : {"\nalgo = madqn-robotarium\n", "\nforest = 10\n", "\nu_limit = 2\n",
                           "\nstarts = uniform\n", "\nteam_sizes = 4\n", "\nfire_sizes = 1,2,3\n",
                           "\naction_rule = fire-first\n", "\nselected = run "}) {
    EXPECT_NE(m.notes.find(line), std::string::npos) << line << " not in the notes:\n" << m.notes;
  }
}

TEST(MadqnPolicy, ShippedRobotariumModelBeatsTheHeuristicInTheHardwareConfiguration) {
  // Statistical: 300 episodes per policy and fire size on seeds far from the evaluation seeds
  // (0..999), the training's and the validation's (from 1,000,000,000). Over 1,000 episodes per
  // cell (seeds 0..999, docs/results.md) the model wins 63.8 / 26.6 / 4.7% (1x1 / 2x2 / 3x3
  // fire) against 45.9 / 12.4 / 2.3% and keeps mean f 0.787 / 0.601 / 0.431 against 0.582 /
  // 0.354 / 0.239. With 300 episodes the standard error of a win difference is about 4.0 /
  // 3.2 / 1.5 points and of a mean-f difference about 0.03, so the margins below (5 points of
  // wins in the 1x1 and 2x2 cells, 6 points pooled over the three (SE ~2.0), 0.08 of mean f in
  // every cell) sit 2.5 to 4 standard errors under the measured differences: they fail when the
  // model, its rule or the world options it needs are broken, rarely by chance. On these seeds:
  // wins 58.3 / 30.7 / 4.3% against 43.0 / 15.3 / 2.0%, mean f 0.774 / 0.613 / 0.429 against
  // 0.567 / 0.352 / 0.219.
  const auto model = std::make_shared<const QModel>(LoadModel(RobotariumModelPath()));
  const core::PolicyFactory madqn = [model] { return std::make_unique<MadqnPolicy>(model); };
  const core::PolicyFactory heuristic = core::MakePolicyFactory("heuristic", "");
  constexpr int kEpisodes = 300;
  double madqn_wins = 0.0;
  double heuristic_wins = 0.0;
  for (const int fires : {1, 2, 3}) {
    const std::uint64_t seed = 720'000'000 + 1'000'000 * static_cast<std::uint64_t>(fires);
    const core::EvalSummary m = core::Evaluate(HardwareWorld(fires), madqn, seed, kEpisodes, 2);
    const core::EvalSummary h = core::Evaluate(HardwareWorld(fires), heuristic, seed, kEpisodes, 2);
    EXPECT_GT(m.mean_f, h.mean_f + 0.08)
        << fires << "x" << fires << ": madqn mean f " << m.mean_f << " heuristic " << h.mean_f;
    if (fires <= 2) {
      EXPECT_GT(m.win, h.win + 0.05)
          << fires << "x" << fires << ": madqn win " << m.win << " heuristic " << h.win;
    }
    madqn_wins += m.win / 3;
    heuristic_wins += h.win / 3;
  }
  EXPECT_GT(madqn_wins, heuristic_wins + 0.06)
      << "pooled: madqn " << madqn_wins << " heuristic " << heuristic_wins;
}

TEST(Bounds, ChooseAllowedMoveTakesTheRulesBestAllowedMove) {
  core::Observation o = ObsWithImage("000000000");
  const float q[9] = {5, 9, 1, 0, 2, 0, 0, 0, 3};  // up (1) best, then up-left (0)
  for (const ActionRule rule : {ActionRule::kArgmax, ActionRule::kTankEconomy,
                                ActionRule::kBeaconEconomy, ActionRule::kFireFirst}) {
    EXPECT_EQ(ChooseAllowedMove(rule, o, q), 1) << ActionRuleName(rule);
    o.allowed = core::kAllMovesMask & ~(1u << 1);  // up leaves the frame
    EXPECT_EQ(ChooseAllowedMove(rule, o, q), 0) << ActionRuleName(rule);
    o.allowed = (1u << 4) | (1u << 7) | (1u << 8);  // in a corner: stay, down, down-right
    EXPECT_EQ(ChooseAllowedMove(rule, o, q), 8) << ActionRuleName(rule);
    o.allowed = 0;  // outside the frame: the plain choice (AgentBrain::Commit clamps it)
    EXPECT_EQ(ChooseAllowedMove(rule, o, q), ChooseMove(rule, o, q)) << ActionRuleName(rule);
    o.allowed = core::kAllMovesMask;
  }
  // Fire first keeps going for an allowed burning tree, and never for one outside the frame.
  o = ObsWithImage("000001100");  // burning right (5) and down-left (6)
  EXPECT_EQ(ChooseAllowedMove(ActionRule::kFireFirst, o, q), 5);
  o.allowed = core::kAllMovesMask & ~(1u << 5);
  EXPECT_EQ(ChooseAllowedMove(ActionRule::kFireFirst, o, q), 6);
}

TEST(Bounds, MadqnPolicyTakesTheBestAllowedQ) {
  // A network that prefers down (7), then up-right (2), whatever it sees.
  auto m = std::make_shared<QModel>();
  m->net = Mlp({14, 4, 9});
  m->net.bias(1)(7) = 1.0f;
  m->net.bias(1)(2) = 0.5f;
  MadqnPolicy policy(m);
  std::vector<core::Observation> obs = SomeObservations();
  obs.resize(3);
  obs[1].allowed = core::kAllMovesMask & ~(1u << 7);  // on the bottom edge
  obs[2].allowed = (1u << 3) | (1u << 4);             // only left and stay
  std::vector<core::Move> moves(obs.size());
  policy.Act(obs, moves);
  EXPECT_EQ(moves[0], core::Move::kDown);
  EXPECT_EQ(moves[1], core::Move::kUpRight);
  EXPECT_EQ(moves[2], core::Move::kLeft);  // left and stay tie at Q = 0: the lower index
}

// Both shipped models with --bounds rim and forest: no agent ever stands outside the frame (the
// robotarium model drives out of it without bounds: issue 20's goals_outside).
TEST(Bounds, ShippedModelsNeverLeaveTheFrame) {
  const std::string default_model = DefaultModelPath();
  for (const std::string& path : {default_model, RobotariumModelPath()}) {
    MadqnPolicy policy(std::make_shared<const QModel>(LoadModel(path)));
    for (const core::Bounds bounds : {core::Bounds::kRim, core::Bounds::kForest}) {
      for (const int fires : {1, 2}) {
        const core::testing::BoundsCheck check =
            core::testing::CheckBounds(HardwareWorld(fires, bounds), 100, policy);
        EXPECT_EQ(check.outside, 0) << path << " " << core::BoundsName(bounds);
        EXPECT_EQ(check.mismatches, 0) << path << " " << core::BoundsName(bounds);
        EXPECT_GT(check.unbounded, 0) << path << " " << core::BoundsName(bounds);
      }
    }
  }
}

TEST(MadqnPolicy, InferenceRunsUnderFlushToZero) {
  EXPECT_FALSE(ScopedFlushDenormals::Active());
  {
    ScopedFlushDenormals ftz;
    EXPECT_TRUE(ScopedFlushDenormals::Active());
    volatile float tiny = 1e-38f;
    volatile float scaled = tiny * 1e-3f;  // a denormal result flushes to zero
    EXPECT_EQ(scaled, 0.0f);
  }
  EXPECT_FALSE(ScopedFlushDenormals::Active());
}

// Only the rules that exclude remembered trees ask the simulator for the interval memory; the
// shipped models both do (RunEpisode keeps it for them).
TEST(MadqnPolicy, OnlyTheMemoryRulesNeedTheIntervalMemory) {
  EXPECT_TRUE(MadqnPolicy(std::make_shared<const QModel>(LoadModel(DefaultModelPath())))
                  .needs_interval_memory());
  EXPECT_TRUE(MadqnPolicy(std::make_shared<const QModel>(LoadModel(RobotariumModelPath())))
                  .needs_interval_memory());
  QModel argmax = LoadModel(DefaultModelPath());
  argmax.action_rule = ActionRule::kArgmax;
  EXPECT_FALSE(MadqnPolicy(std::make_shared<const QModel>(argmax)).needs_interval_memory());
  argmax.action_rule = ActionRule::kTankEconomy;
  EXPECT_FALSE(MadqnPolicy(std::make_shared<const QModel>(argmax)).needs_interval_memory());
}

}  // namespace
}  // namespace firefleet::learning
