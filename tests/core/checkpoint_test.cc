// World checkpoints: a restored world continues exactly as the original, and damaged files are
// rejected with a clear error.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "runtime/core/check.h"
#include "runtime/core/checkpoint.h"
#include "runtime/core/simulator.h"

namespace firefleet::core {
namespace {

WorldConfig TenAgents() {
  WorldConfig c;
  c.agents = 10;
  return c;
}

TEST(Checkpoint, ResumedEpisodeEndsExactlyAsTheUninterruptedOne) {
  const WorldConfig config = TenAgents();
  HeuristicPolicy policy;
  const EpisodeResult reference = RunEpisode(config, 21, &policy);

  // Run 20 model updates, checkpoint, then continue in a fresh world + the same brains.
  Simulation sim(config, 21);
  MoveChooser chooser;
  std::vector<Move> moves;
  while (sim.world().t() < 20) {
    chooser.Choose(sim.Sense(), policy, moves);
    sim.Act(moves);
  }
  const std::vector<std::uint8_t> bytes =
      SerializeCheckpoint(CaptureCheckpoint(sim.world(), 1, 21));
  World restored(config, 999);  // different seed: everything must come from the checkpoint
  RestoreCheckpoint(DeserializeCheckpoint(bytes), restored);
  EXPECT_EQ(restored.tau(), sim.world().tau());
  EXPECT_EQ(restored.forest().DigestHex(), sim.world().forest().DigestHex());
  EXPECT_EQ(restored.forest().on_fire(), sim.world().forest().on_fire());

  // Continue the original; step the restored world with the same decisions.
  std::vector<AgentBrain> brains(sim.brains().begin(), sim.brains().end());
  while (!sim.Done()) {
    const std::vector<Observation>& obs = sim.Sense();
    chooser.Choose(obs, policy, moves);
    std::vector<Decision> decisions;
    for (size_t k = 0; k < brains.size(); ++k) {
      brains[k].Sense(obs[k]);
      decisions.push_back(brains[k].Commit(obs[k], moves[k]));
      if (brains[k].needs_refill()) brains[k].Refill();
    }
    sim.Act(moves);
    restored.Step(decisions);
    ASSERT_EQ(restored.poses()[0], sim.world().poses()[0]);
  }
  EXPECT_TRUE(restored.Done());
  EXPECT_EQ(restored.forest().DigestHex(), reference.forest_digest);
  EXPECT_EQ(sim.Result().forest_digest, reference.forest_digest);
}

TEST(Checkpoint, FileRoundTripIsAtomicAndExact) {
  const WorldConfig config = TenAgents();
  World world(config, 5);
  const std::string path =
      (std::filesystem::temp_directory_path() / ("ffwc_test_" + std::to_string(::getpid()))).string();
  const WorldCheckpoint a = CaptureCheckpoint(world, 7, 5);
  SaveCheckpointFile(path, a);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  const WorldCheckpoint b = LoadCheckpointFile(path);
  EXPECT_EQ(b.episode, 7u);
  EXPECT_EQ(b.seed, 5u);
  EXPECT_EQ(b.rng, a.rng);
  EXPECT_EQ(b.poses, a.poses);
  EXPECT_EQ(b.cells, a.cells);
  std::filesystem::remove(path);
}

TEST(Checkpoint, RejectsTruncatedCorruptedAndForeignBytes) {
  World world(TenAgents(), 5);
  const std::vector<std::uint8_t> good = SerializeCheckpoint(CaptureCheckpoint(world, 1, 5));
  std::vector<std::uint8_t> truncated(good.begin(), good.begin() + good.size() / 2);
  EXPECT_THROW(DeserializeCheckpoint(truncated), Error);
  std::vector<std::uint8_t> flipped = good;
  flipped[100] ^= 0x01;
  EXPECT_THROW(DeserializeCheckpoint(flipped), Error);
  std::vector<std::uint8_t> foreign = good;
  foreign[0] = 'X';
  EXPECT_THROW(DeserializeCheckpoint(foreign), Error);
  EXPECT_THROW(DeserializeCheckpoint(std::vector<std::uint8_t>{}), Error);
  EXPECT_THROW(LoadCheckpointFile("/nonexistent/firefleet.ckpt"), Error);
}

TEST(Checkpoint, RejectsACheckpointOfAnotherWorld) {
  World ten(TenAgents(), 5);
  WorldConfig five_config = TenAgents();
  five_config.agents = 5;
  World five(five_config, 5);
  EXPECT_THROW(RestoreCheckpoint(CaptureCheckpoint(ten, 1, 5), five), Error);
}

}  // namespace
}  // namespace firefleet::core
