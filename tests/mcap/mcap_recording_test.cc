// MCAP recordings through RecordingReader: the same topics, samples, times and meta as written,
// derived (Foxglove) channels left out, and a recording whose writer never closed it readable.
#include <gtest/gtest.h>

#include "tests/viz/temp_dir.h"
#include "tools/viz/foxglove.h"
#include "tools/viz/mcap_recording.h"
#include "tools/viz/recording.h"

namespace firefleet::viz {
namespace {

std::string TempPath(const std::string& name) { return testing::TempPath("mcap_rec", name); }

TEST(McapRecording, ReadsBackAsARecordingWithoutTheDerivedChannels) {
  const std::string path = TempPath("rec.mcap");
  {
    McapRecordingWriter w(path, {{"domain", "9"}}, true, mcap::WriterOptions{});
    EXPECT_EQ(w.AddTopic("firefleet/world/tick", "firefleet::msg::WorldTick", "module x {};"), 0);
    EXPECT_EQ(
        w.AddChannel("firefleet/foxglove/forest", foxglove::kMessageEncoding, foxglove::kGridSchema,
                     foxglove::kSchemaEncoding, foxglove::GridJsonSchema()),
        1);
    EXPECT_EQ(w.AddTopic("firefleet/world/result", "firefleet::msg::EpisodeResult", "module y {};"), 2);
    const std::uint8_t a[] = {0, 1, 0, 0, 7}, b[] = {0, 1, 0, 0, 8, 9};
    w.Append(0, 1'000, a, sizeof a);
    const std::vector<std::uint8_t> grid = foxglove::EncodeForestGrid(1, 2, 2, {0, 1, 2, 0});
    w.Append(1, 2'000, grid.data(), grid.size());
    w.Append(2, 3'000, b, sizeof b);
  }
  const RecordingReader r(path);
  ASSERT_EQ(r.topics().size(), 2u);
  EXPECT_EQ(r.topics()[0].name, "firefleet/world/tick");
  EXPECT_EQ(r.topics()[1].type, "firefleet::msg::EpisodeResult");
  EXPECT_EQ(r.FindTopic("firefleet/foxglove/forest"), -1);
  EXPECT_EQ(r.Meta("domain"), "9");
  EXPECT_EQ(r.Meta("format"), "mcap");
  EXPECT_EQ(r.CountSamples(), 2);
  std::vector<RecordedSample> got;
  r.ForEach([&](const RecordedSample& s) {
    got.push_back(s);
    return true;
  });
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].topic, 0);
  EXPECT_EQ(got[0].t_ns, 1'000);
  EXPECT_EQ(got[0].data, (std::vector<std::uint8_t>{0, 1, 0, 0, 7}));
  EXPECT_EQ(got[1].topic, 1);
  EXPECT_EQ(got[1].t_ns, 3'000);
  EXPECT_TRUE(got[1].writer.empty());
}

TEST(McapRecording, AFlushedButNeverClosedRecordingIsReadable) {
  const std::string path = TempPath("open.mcap");
  // The writer is leaked on purpose (as a killed recorder would leave it): flushed, never closed.
  auto* w = new McapRecordingWriter(path, {}, true, mcap::WriterOptions{});
  w->AddTopic("firefleet/world/tick", "firefleet::msg::WorldTick", "module x {};");
  const std::uint8_t a[] = {0, 1, 0, 0, 1};
  for (int i = 0; i < 5; ++i) w->Append(0, i, a, sizeof a);
  w->Flush();
  w->Append(0, 9, a, sizeof a);  // in the open chunk: lost
  EXPECT_EQ(RecordingReader(path).CountSamples(), 5);
  delete w;
  EXPECT_EQ(RecordingReader(path).CountSamples(), 6);
}

TEST(Recording, SqliteNamesAreToldByTheirExtension) {
  EXPECT_TRUE(LooksLikeSqliteName("out/a.db"));
  EXPECT_TRUE(LooksLikeSqliteName("a.sqlite3"));
  EXPECT_FALSE(LooksLikeSqliteName("a.mcap"));
  EXPECT_FALSE(LooksLikeSqliteName("db"));
}

}  // namespace
}  // namespace firefleet::viz
