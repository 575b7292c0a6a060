// The forest trainer: a fixed seed replays bit for bit, a resumed training equals an
// uninterrupted one, and configuration errors are named.
#include "runtime/core/learning/dqn_trainer.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "runtime/core/check.h"

namespace firefleet::learning {
namespace {

TrainConfig Tiny() {
  TrainConfig c = TrainConfig::Plus();
  c.hidden = {16};
  c.episodes = 4;
  c.runs = 2;
  c.t_limit = 15;
  c.team_sizes = {3, 5};
  c.fire_sizes = {4};
  c.prefill = 100;
  c.replay_capacity = 5000;
  c.epsilon_updates = 200;
  c.target_sync = 50;
  c.validate_every = 2;
  c.validate_after = 2;
  c.validation_episodes = 2;
  c.final_validation_episodes = 2;
  c.final_candidates = 2;
  c.threads = 1;
  c.validation_cells.resize(2);
  for (ValidationCell& v : c.validation_cells) v.agents = 3;
  return c;
}

std::vector<std::uint8_t> Params(const TrainResult& r) {
  return SerializeModel(r.model);
}

// Checkpoints after every episode to `path`; resumes from it when `resume`, else throws from the
// progress hook at the `interrupt_at`-th episode reported.
TrainHooks CheckpointHooks(const std::string& path, bool resume, int interrupt_at, int& seen) {
  TrainHooks hooks;
  hooks.checkpoint_path = path;
  hooks.checkpoint_every = 1;
  hooks.resume = resume;
  if (!resume) {
    hooks.on_episode = [&seen, interrupt_at](const EpisodeStats&) {
      if (++seen == interrupt_at) throw std::runtime_error("interrupted");
    };
  }
  return hooks;
}

TEST(Train, FixedSeedReplaysExactly) {
  const TrainResult a = Train(Tiny());
  const TrainResult b = Train(Tiny());
  EXPECT_EQ(a.model.notes, b.model.notes);
  EXPECT_TRUE(std::equal(a.model.net.params().begin(), a.model.net.params().end(),
                         b.model.net.params().begin()));
  EXPECT_EQ(Params(a), Params(b));
  EXPECT_EQ(a.updates, b.updates);
  EXPECT_EQ(a.episodes, 8);
  EXPECT_TRUE(a.selected);
  TrainConfig other = Tiny();
  other.seed = 1;
  EXPECT_NE(Params(Train(other)), Params(a));
}

TEST(Train, ResumeFromACheckpointEqualsAnUninterruptedRun) {
  const std::string ckpt = ::testing::TempDir() + "/train_resume.ckpt";
  std::remove(ckpt.c_str());
  const TrainResult full = Train(Tiny());

  // Stop after the first checkpoint by training a shorter schedule that writes the same state:
  // run the same configuration with a hook that aborts after episode 3 of run 1.
  int seen = 0;
  EXPECT_THROW(Train(Tiny(), CheckpointHooks(ckpt, false, 3, seen)), std::runtime_error);
  const TrainHooks resume = CheckpointHooks(ckpt, true, 0, seen);
  const TrainResult resumed = Train(Tiny(), resume);
  EXPECT_EQ(Params(resumed), Params(full));
  EXPECT_EQ(resumed.updates, full.updates);
  EXPECT_EQ(resumed.episodes, full.episodes);

  // A checkpoint of another configuration is refused.
  TrainConfig other = Tiny();
  other.learning_rate = 1e-3f;
  EXPECT_THROW(Train(other, resume), Error);
  std::remove(ckpt.c_str());
}

TEST(Train, ModelBytesDoNotDependOnTheThreadCount) {
  // Three runs on one, two and three threads: the runs train in parallel and validate on the
  // threads left, and the model written is the same byte for byte (thread counts are not
  // hyper-parameters: the notes do not record them).
  TrainConfig c = Tiny();
  c.runs = 3;
  const std::vector<std::uint8_t> one = Params(Train(c));
  c.threads = 2;
  const TrainResult two = Train(c);
  EXPECT_EQ(Params(two), one);
  EXPECT_EQ(two.episodes, 12);
  c.threads = 3;
  EXPECT_EQ(Params(Train(c)), one);
  EXPECT_EQ(two.model.notes.find("threads"), std::string::npos);
}

TEST(Train, ParallelRunsResumeFromACheckpoint) {
  // Interrupted while two runs train in parallel, resumed with another thread count: the same
  // model as the uninterrupted training.
  const std::string ckpt = ::testing::TempDir() + "/train_resume_parallel.ckpt";
  std::remove(ckpt.c_str());
  TrainConfig c = Tiny();
  c.runs = 3;
  const std::vector<std::uint8_t> full = Params(Train(c));
  c.threads = 2;
  int seen = 0;
  EXPECT_THROW(Train(c, CheckpointHooks(ckpt, false, 5, seen)), std::runtime_error);
  c.threads = 1;
  EXPECT_EQ(Params(Train(c, CheckpointHooks(ckpt, true, 0, seen))), full);
  std::remove(ckpt.c_str());
}

TEST(Train, ModelNotesRecordTheHyperParameters) {
  const TrainResult r = Train(Tiny());
  EXPECT_NE(r.model.notes.find("algo = madqn-plus"), std::string::npos);
  EXPECT_NE(r.model.notes.find("selected = run"), std::string::npos);
  EXPECT_EQ(r.model.layout, FeatureLayout::kExtended);
  EXPECT_EQ(r.model.action_rule, ActionRule::kBeaconEconomy);
  EXPECT_NE(r.model.notes.find("\naction_rule = beacon-economy\n"), std::string::npos);
  EXPECT_NE(r.model.notes.find("train_action_rule = tank-economy\n"), std::string::npos);
  EXPECT_NE(r.model.notes.find("selection_margin_cap = 0.05\n"), std::string::npos);
  EXPECT_NE(r.model.notes.find("capacities = 0\n"), std::string::npos);
}

TEST(Train, TankLayoutAndLimitedEpisodesTrain) {
  // The extended-tank layout with capacity-10 legacy episodes in the mix trains and records both.
  TrainConfig c = Tiny();
  c.layout = FeatureLayout::kExtendedTank;
  c.capacities = {0, 10};
  c.limited_wasted_drop_penalty = 1.0;
  c.terminal_on_empty = true;
  const TrainResult r = Train(c);
  EXPECT_EQ(r.model.layout, FeatureLayout::kExtendedTank);
  EXPECT_EQ(r.model.net.input_size(), 37);
  EXPECT_NE(r.model.notes.find("capacities = 0,10"), std::string::npos);
  EXPECT_NE(r.model.notes.find("limited_refill = legacy"), std::string::npos);
  EXPECT_NE(r.model.notes.find("terminal_on_empty = true"), std::string::npos);
}

bool SameParams(const TrainResult& a, const TrainResult& b) {
  return std::equal(a.model.net.params().begin(), a.model.net.params().end(),
                    b.model.net.params().begin());
}

TEST(Train, LimitedOnlyTermsLeaveUnlimitedTrainingUnchanged) {
  // The limited-tank penalty and terminal-on-empty act only on agents whose tank is finite: with
  // unlimited episodes only, the trained network is bit for bit the one without them.
  TrainConfig base = Tiny();
  base.capacities = {0};
  base.limited_wasted_drop_penalty = 0.0;
  base.terminal_on_empty = false;
  TrainConfig with = base;
  with.limited_wasted_drop_penalty = 5.0;
  with.terminal_on_empty = true;
  const TrainResult a = Train(base);
  EXPECT_TRUE(SameParams(a, Train(with)));
  // With capacity-10 legacy episodes they change the training.
  base.capacities = {10};
  base.team_sizes = {8};
  base.t_limit = 60;
  with.capacities = {10};
  with.team_sizes = {8};
  with.t_limit = 60;
  const TrainResult b = Train(base);
  TrainConfig penalty_only = with;
  penalty_only.terminal_on_empty = false;
  EXPECT_FALSE(SameParams(b, Train(penalty_only)));
  TrainConfig terminal_only = with;
  terminal_only.limited_wasted_drop_penalty = 0.0;
  EXPECT_FALSE(SameParams(b, Train(terminal_only)));
}

TEST(Train, DefaultCapacityListKeepsTheRandomStream) {
  // capacities = {0} draws nothing, so configurations from before the capacity mix replay.
  TrainConfig a = Tiny();
  a.capacities = {0};
  TrainConfig b = a;
  b.capacities = {0, 0};  // draws (always 0), so the stream shifts
  EXPECT_FALSE(SameParams(Train(a), Train(b)));
}

TEST(Train, DefaultWindAndIgnitionListsKeepTheRandomStream) {
  // wind_speeds = {0} and ignitions = {1} draw nothing, and a random direction is drawn only for
  // an episode with wind, so configurations without the lists train byte for byte as before.
  TrainConfig a = Tiny();
  TrainConfig b = a;
  b.wind_speeds = {0.0};
  b.ignitions = {1};
  b.random_wind_direction = true;
  const TrainResult ra = Train(a);
  const TrainResult rb = Train(b);
  EXPECT_TRUE(SameParams(ra, rb));
  EXPECT_EQ(ra.model.notes.find("wind"), std::string::npos);
  EXPECT_EQ(ra.model.notes.find("ignitions"), std::string::npos);
  EXPECT_NE(rb.model.notes.find("random_wind_direction = true"), std::string::npos);
}

TEST(Train, WindAndIgnitionListsReachTrainingEpisodes) {
  // The extended-wind layout with wind speeds, random directions and several ignitions trains,
  // records the lists in the notes and changes the network.
  TrainConfig c = Tiny();
  c.layout = FeatureLayout::kExtendedWind;
  const TrainResult calm = Train(c);
  EXPECT_EQ(calm.model.layout, FeatureLayout::kExtendedWind);
  EXPECT_EQ(calm.model.net.input_size(), 37);
  c.wind_speeds = {0.0, 3.0, 8.0};
  c.random_wind_direction = true;
  c.ignitions = {1, 3};
  const TrainResult r = Train(c);
  EXPECT_NE(r.model.notes.find("\nwind_speeds = 0,3,8\nrandom_wind_direction = true\n"
                               "ignitions = 1,3\n"),
            std::string::npos)
      << r.model.notes;
  EXPECT_FALSE(SameParams(calm, r));
  EXPECT_TRUE(SameParams(r, Train(c)));  // still replays exactly
  c.wind_speeds = {-1.0};
  EXPECT_THROW(c.Validate(), Error);
  c.wind_speeds = {3.0};
  c.ignitions = {0};
  EXPECT_THROW(c.Validate(), Error);
}

TEST(TrainConfig, BadValuesAreNamed) {
  TrainConfig c = Tiny();
  c.n_step = 0;
  try {
    c.Validate();
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("n-step"), std::string::npos);
  }
  c = Tiny();
  c.team_sizes.clear();
  EXPECT_THROW(c.Validate(), Error);
  c = Tiny();
  c.gamma = 1.5f;
  EXPECT_THROW(c.Validate(), Error);
  c = Tiny();
  c.capacities = {0, -1};
  EXPECT_THROW(c.Validate(), Error);
  c = Tiny();
  c.capacities.clear();
  EXPECT_THROW(c.Validate(), Error);
  c = Tiny();
  c.limited_wasted_drop_penalty = -1.0;
  EXPECT_THROW(c.Validate(), Error);
}

TEST(TrainConfig, SelectionScoreCapsEachCellsMargin) {
  TrainConfig c;
  c.validation_cells.resize(2);
  c.validation_cells[0].target_win = 0.5;
  c.validation_cells[1].target_win = 0.2;
  // No cap: (0.1 + 0.3) / 2; a shortfall counts twice: (-0.1 - 0.1 + 0.3) / 2.
  EXPECT_NEAR(SelectionScore(c, {0.6, 0.5}), 0.2, 1e-12);
  EXPECT_NEAR(SelectionScore(c, {0.4, 0.5}), 0.05, 1e-12);
  c.selection_margin_cap = 0.05;
  // Capped: a cell far above its target earns no more than 0.05, so the close cell decides.
  EXPECT_NEAR(SelectionScore(c, {0.6, 0.5}), 0.05, 1e-12);
  EXPECT_NEAR(SelectionScore(c, {0.52, 0.9}), 0.035, 1e-12);
  EXPECT_GT(SelectionScore(c, {0.56, 0.3}), SelectionScore(c, {0.52, 0.9}));
  EXPECT_NEAR(SelectionScore(c, {0.4, 0.5}), -0.075, 1e-12);
  c.selection_margin_cap = -0.1;
  EXPECT_THROW(c.Validate(), Error);
}

TEST(TrainConfig, PaperConfigurationIsSpecSection3) {
  const TrainConfig c = TrainConfig::Paper();
  EXPECT_EQ(c.episodes, 110);
  EXPECT_EQ(c.replay_capacity, 1'000'000);
  EXPECT_EQ(c.prefill, 5000);
  EXPECT_EQ(c.batch, 32);
  EXPECT_FLOAT_EQ(c.learning_rate, 1e-4f);
  EXPECT_FLOAT_EQ(c.gamma, 0.95f);
  EXPECT_EQ(c.target_sync, 6000);
  EXPECT_EQ(c.epsilon_updates, 20000);
  EXPECT_DOUBLE_EQ(c.epsilon_end, 0.15);
  EXPECT_FALSE(c.huber);
  EXPECT_FALSE(c.double_dqn);
  EXPECT_EQ(c.n_step, 1);
  EXPECT_EQ(c.team_sizes, std::vector<int>{10});
  EXPECT_EQ(c.fire_sizes, std::vector<int>{4});
  EXPECT_EQ(c.layout, FeatureLayout::kPaper);
  EXPECT_EQ(c.validate_every, 0);
  EXPECT_EQ(c.capacities, std::vector<int>{0});
  EXPECT_EQ(c.limited_wasted_drop_penalty, 0.0);
  EXPECT_FALSE(c.terminal_on_empty);
}

}  // namespace
}  // namespace firefleet::learning

namespace firefleet::learning {
namespace {

TEST(TrainConfig, ShippedDefaultModelNotesAreTheUnchangedPlusPreset) {
  // The world options added for the hardware configuration (u_limit, starts) and the training
  // terms added with them print only when set, so madqn-plus still describes itself exactly as
  // in the notes of the model it produced (whose last line, "threads = 2", is no longer written:
  // the thread count does not change the model).
  const QModel shipped = LoadModel(DefaultModelPath());
  const std::string expected = "firefleet train\n" + Describe(TrainConfig::Plus());
  EXPECT_EQ(shipped.notes.substr(0, expected.size()), expected);
  EXPECT_EQ(Describe(TrainConfig::Plus()).find("u_limit"), std::string::npos);
}

TEST(TrainConfig, RobotariumPresetIsTheHardwareConfiguration) {
  const TrainConfig c = TrainConfig::Robotarium();
  EXPECT_NO_THROW(c.Validate());
  EXPECT_EQ(c.forest, 10);
  EXPECT_EQ(c.u_limit, 2);
  EXPECT_EQ(c.start_mode, core::StartMode::kUniform);
  EXPECT_EQ(c.team_sizes, std::vector<int>{4});
  EXPECT_EQ(c.fire_sizes, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(c.action_rule, ActionRule::kFireFirst);
  EXPECT_EQ(c.train_action_rule, ActionRule::kFireFirst);
  const std::string d = Describe(c);
  EXPECT_NE(d.find("algo = madqn-robotarium\nforest = 10\nu_limit = 2\nstarts = uniform\n"),
            std::string::npos)
      << d;
  for (const ValidationCell& v : c.validation_cells) {
    EXPECT_EQ(v.agents, 4);
    EXPECT_EQ(v.capacity, 0);
  }
}

TEST(Train, WorldOptionsReachTrainingEpisodes) {
  // A tiny training on 10 x 10 with uniform starts and u_limit 2 runs and records both; with
  // reference starts (made for 50 x 50) most agents would start outside a 10 x 10 forest.
  TrainConfig c = Tiny();
  c.forest = 10;
  c.u_limit = 2;
  c.start_mode = core::StartMode::kUniform;
  c.fire_sizes = {1, 2};
  for (ValidationCell& v : c.validation_cells) v.fires = 2;
  const TrainResult r = Train(c);
  EXPECT_NE(r.model.notes.find("\nforest = 10\nu_limit = 2\nstarts = uniform\n"), std::string::npos);
  TrainConfig six = c;
  six.u_limit = 6;
  EXPECT_NE(Params(Train(six)), Params(r));
  c.u_limit = 0;
  EXPECT_THROW(c.Validate(), Error);
}

TEST(Train, BoundsReachTrainingEpisodesAndTheNotes) {
  // A tiny hardware-sized training with --bounds forest: the brains keep every move (greedy,
  // exploring or approaching) on the forest, so the transitions differ from an unbounded run,
  // and the notes record the bounds; unbounded notes have no bounds line (older models' bytes).
  TrainConfig c = Tiny();
  c.forest = 10;
  c.u_limit = 2;
  c.start_mode = core::StartMode::kUniform;
  c.fire_sizes = {1, 2};
  c.random_explore = 0.5;  // random moves leave the forest often without bounds
  for (ValidationCell& v : c.validation_cells) v.fires = 2;
  const TrainResult free = Train(c);
  EXPECT_EQ(free.model.notes.find("bounds"), std::string::npos);
  c.bounds = core::Bounds::kForest;
  const TrainResult bounded = Train(c);
  EXPECT_NE(bounded.model.notes.find("\nstarts = uniform\nbounds = forest\n"), std::string::npos)
      << bounded.model.notes;
  EXPECT_NE(Params(bounded), Params(free));
}

}  // namespace
}  // namespace firefleet::learning
