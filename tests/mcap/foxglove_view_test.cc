// What the recorder and the bridge derive from samples, and how they treat bad ones: the IDL
// text of every topic's type resolves, FoxgloveView draws valid samples and counts bad ones,
// SampleToJson gives the IDL fields or nothing.
#include "tools/viz/dds/foxglove_view.h"

#include <gtest/gtest.h>

#include "runtime/dds/topics.h"
#include "tests/viz/error_of.h"
#include "tools/viz/dds/idl_texts.h"
#include "tools/viz/dds/ros2msg_texts.h"
#include "tools/viz/dds/sample_json.h"
#include "tools/viz/dds/topic_bridge.h"
#include "tools/viz/foxglove.h"

namespace firefleet::viz {
namespace {

msg::ForestFrame Frame(int height, int width, size_t cells) {
  msg::ForestFrame f;
  f.height(static_cast<std::uint16_t>(height));
  f.width(static_cast<std::uint16_t>(width));
  f.cells(std::vector<std::uint8_t>(cells, 1));
  return f;
}

TEST(IdlTexts, EveryTopicTypeHasTheIdlFileThatDefinesIt) {
  for (const TopicSpec& t : AllTopics()) {
    const std::string short_name = t.type.substr(t.type.rfind("::") + 2);
    EXPECT_NE(IdlTextOf(t.type).find("struct " + short_name + " {"), std::string::npos) << t.type;
    EXPECT_NE(IdlTextOf(t.type).find("module msg"), std::string::npos) << t.type;
  }
  EXPECT_NE(testing::ErrorOf([] { IdlTextOf("firefleet::msg::NoSuchThing"); }).find("NoSuchThing"),
            std::string::npos);
}

TEST(FoxgloveChannels, DdsTopicsComeFirstThenGridAndScene) {
  const std::vector<FoxgloveChannel>& c = FoxgloveChannels();
  ASSERT_EQ(c.size(), AllTopics().size() + 2);
  for (size_t i = 0; i < AllTopics().size(); ++i) {
    EXPECT_EQ(c[i].topic, AllTopics()[i].name);
    EXPECT_EQ(c[i].dds_topic, static_cast<int>(i));
  }
  EXPECT_EQ(c[GridChannel()].schema_name, "foxglove.Grid");
  EXPECT_EQ(c[SceneChannel()].schema_name, "foxglove.SceneUpdate");
  EXPECT_EQ(c[GridChannel()].dds_topic, -1);
}

TEST(FoxgloveChannels, DdsTopicsHaveRos2MsgOrIdlSchemasAndDerivedOnesJsonSchemas) {
  const std::vector<FoxgloveChannel>& ros2 = FoxgloveChannels(RawSchema::kRos2Msg);
  const std::vector<FoxgloveChannel>& idl = FoxgloveChannels(RawSchema::kOmgIdl);
  for (size_t i = 0; i < AllTopics().size(); ++i) {
    const std::string short_name = AllTopics()[i].type.substr(AllTopics()[i].type.rfind("::") + 2);
    EXPECT_EQ(ros2[i].schema_name, "firefleet_msgs/msg/" + short_name);
    EXPECT_EQ(ros2[i].schema_encoding, "ros2msg");
    EXPECT_EQ(ros2[i].encoding, "cdr");
    EXPECT_EQ(ros2[i].dds_type, AllTopics()[i].type);
    EXPECT_EQ(idl[i].schema_name, AllTopics()[i].type);
    EXPECT_EQ(idl[i].schema_encoding, "omgidl");
    EXPECT_EQ(idl[i].schema, IdlTextOf(AllTopics()[i].type));
  }
  for (int derived : {GridChannel(), SceneChannel()}) {
    EXPECT_EQ(ros2[derived].encoding, "json");
    EXPECT_EQ(ros2[derived].schema_encoding, "jsonschema");
    EXPECT_EQ(idl[derived].schema, ros2[derived].schema);
    EXPECT_TRUE(nlohmann::json::parse(ros2[derived].schema).is_object());
  }
  EXPECT_EQ(ParseRawSchema("omgidl"), RawSchema::kOmgIdl);
  EXPECT_NE(testing::ErrorOf([] { ParseRawSchema("cdr"); }).find("'cdr'"), std::string::npos);
}

TEST(Ros2Msgs, NestedTypesFollowTheMainTextOnceEach) {
  const Ros2Msg& frame = Ros2MsgOf("firefleet::msg::RadioFrame");
  const std::string schema = frame.schema;
  EXPECT_EQ(std::string(frame.name), "firefleet_msgs/msg/RadioFrame");
  EXPECT_NE(schema.find("BeaconPosition[<=1024] beacons\n"), std::string::npos);
  const size_t dep = schema.find("\nMSG: firefleet_msgs/BeaconPosition\n");
  ASSERT_NE(dep, std::string::npos);
  EXPECT_EQ(schema.find("MSG:", dep + 5), std::string::npos);
  EXPECT_EQ(std::string(Ros2MsgOf("firefleet::msg::WorldTick").schema).find("MSG:"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([] { Ros2MsgOf("firefleet::msg::Nope"); }).find("Nope"),
            std::string::npos);
}

TEST(FoxgloveJson, AGridCarriesItsCellsInBase64AndTheSceneItsEntities) {
  const nlohmann::json g =
      nlohmann::json::parse(foxglove::EncodeForestGrid(3'000'000'007ull, 1, 2, {0, 2}));
  EXPECT_EQ(g["timestamp"]["sec"], 3);
  EXPECT_EQ(g["timestamp"]["nsec"], 7);
  EXPECT_EQ(g["column_count"], 2);
  EXPECT_EQ(g["row_stride"], 10);
  // Two cells of 5 bytes: healthy (46, 139, 58, 255, 0) and burnt (60, 52, 48, 255, 2).
  const std::vector<std::uint8_t> cells = {46, 139, 58, 255, 0, 60, 52, 48, 255, 2};
  EXPECT_EQ(g["data"], foxglove::Base64(cells.data(), cells.size()));
  EXPECT_EQ(g["data"], "Los6/wA8NDD/Ag==");
  const nlohmann::json s =
      nlohmann::json::parse(foxglove::EncodeSceneUpdate(1, {{"station", 2, 3, true, ""}}));
  ASSERT_EQ(s["entities"].size(), 1u);
  EXPECT_EQ(s["entities"][0]["id"], "station");
  EXPECT_EQ(s["entities"][0]["cubes"].size(), 1u);
  EXPECT_EQ(s["entities"][0]["texts"].size(), 0u);
  EXPECT_EQ(s["entities"][0]["cubes"][0]["pose"]["position"]["y"], 3.0);
  const std::uint8_t one[] = {'M'};
  EXPECT_EQ(foxglove::Base64(one, 1), "TQ==");
  EXPECT_NE(testing::ErrorOf([] { foxglove::JsonSchemaOf("Nope"); }).find("Nope"),
            std::string::npos);
}

TEST(FoxgloveView, AForestFrameBecomesAGridAndABadOneIsCounted) {
  FoxgloveView view;
  const int forest = TopicIndex(dds::kForestTopic);
  const std::vector<FoxgloveView::Message> ok = view.OnSample(forest, EncodeSample(Frame(3, 4, 12)), 5);
  ASSERT_EQ(ok.size(), 1u);
  EXPECT_EQ(ok[0].channel, GridChannel());
  EXPECT_EQ(ok[0].data, foxglove::EncodeForestGrid(5, 3, 4, std::vector<std::uint8_t>(12, 1)));
  EXPECT_EQ(view.rejected(), 0);
  // Cells that do not fill height x width, an empty lattice, bytes that are no ForestFrame.
  EXPECT_TRUE(view.OnSample(forest, EncodeSample(Frame(3, 4, 11)), 5).empty());
  EXPECT_TRUE(view.OnSample(forest, EncodeSample(Frame(0, 4, 0)), 5).empty());
  EXPECT_TRUE(view.OnSample(forest, {0, 1, 0, 0, 9}, 5).empty());
  EXPECT_EQ(view.rejected(), 3);
}

TEST(FoxgloveView, CameraImagesPlaceAgentsInTheNextTicksSceneAndImplausibleOnesAreCounted) {
  FoxgloveView view;
  const int camera = TopicIndex(dds::kCameraTopic);
  const int tick = TopicIndex(dds::kTickTopic);
  msg::CameraImage c;
  c.agent_id(7);
  c.x(12);
  c.y(30);
  EXPECT_TRUE(view.OnSample(camera, EncodeSample(c), 9).empty());
  c.agent_id(2);
  c.x(4);
  EXPECT_TRUE(view.OnSample(camera, EncodeSample(c), 9).empty());
  const std::vector<FoxgloveView::Message> scene = view.OnSample(tick, EncodeSample(msg::WorldTick{}), 10);
  ASSERT_EQ(scene.size(), 1u);
  EXPECT_EQ(scene[0].channel, SceneChannel());
  // Both agents in one message, by id.
  EXPECT_EQ(scene[0].data, foxglove::EncodeSceneUpdate(10, {{"agent_2", 4, 30, false, "2"},
                                                           {"agent_7", 12, 30, false, "7"}}));
  c.x(1'000'000);
  EXPECT_TRUE(view.OnSample(camera, EncodeSample(c), 9).empty());
  c.x(12);
  c.agent_id(0xFFFFFFFFu);
  EXPECT_TRUE(view.OnSample(camera, EncodeSample(c), 9).empty());
  EXPECT_EQ(view.rejected(), 2);
  // A tick of the next episode draws no agent of the last one; the station stays.
  msg::StationInfo s;
  s.x(1);
  s.y(1);
  EXPECT_EQ(view.OnSample(TopicIndex(dds::kStationInfoTopic), EncodeSample(s), 11).size(), 1u);
  msg::WorldTick next;
  next.episode(1);
  const std::vector<FoxgloveView::Message> later = view.OnSample(tick, EncodeSample(next), 12);
  ASSERT_EQ(later.size(), 1u);
  EXPECT_EQ(later[0].data, foxglove::EncodeSceneUpdate(12, {{"station", 1, 1, true, "station"}}));
  // Undecodable ticks are counted; other topics give nothing and are not rejects.
  EXPECT_TRUE(view.OnSample(tick, {0, 1, 0, 0}, 9).empty());
  EXPECT_EQ(view.rejected(), 3);
  EXPECT_TRUE(view.OnSample(TopicIndex(dds::kResultTopic), EncodeSample(msg::EpisodeResult{}), 9).empty());
  EXPECT_EQ(view.rejected(), 3);
}

TEST(FoxgloveView, AtMostKMaxAgentsAreKept) {
  FoxgloveView view;
  msg::CameraImage c;
  for (std::uint32_t id = 0; id <= FoxgloveView::kMaxAgents; ++id) {
    c.agent_id(id);
    view.OnSample(TopicIndex(dds::kCameraTopic), EncodeSample(c), 1);
  }
  EXPECT_EQ(view.rejected(), 1);
  c.agent_id(3);  // a known one still moves
  view.OnSample(TopicIndex(dds::kCameraTopic), EncodeSample(c), 1);
  EXPECT_EQ(view.rejected(), 1);
}

TEST(SampleJson, ATickHasItsIdlFieldsAndGarbageHasNone) {
  msg::WorldTick t;
  t.episode(2);
  t.tau(41);
  t.burnt(5);
  const std::optional<nlohmann::json> j = SampleToJson(TopicIndex(dds::kTickTopic), EncodeSample(t));
  ASSERT_TRUE(j.has_value());
  EXPECT_EQ((*j)["episode"], 2);
  EXPECT_EQ((*j)["tau"], 41);
  EXPECT_EQ((*j)["burnt"], 5);
  EXPECT_EQ(j->size(), 8u);
  EXPECT_FALSE(SampleToJson(TopicIndex(dds::kTickTopic), {0, 1, 0, 0}).has_value());
  EXPECT_FALSE(SampleToJson(-1, EncodeSample(t)).has_value());
  msg::EpisodeResult r;
  r.forest_digest("0123456789abcdef");
  EXPECT_EQ((*SampleToJson(TopicIndex(dds::kResultTopic), EncodeSample(r)))["forest_digest"], "0123456789abcdef");
}

}  // namespace
}  // namespace firefleet::viz

namespace firefleet::viz {
namespace {

// The fire alert's world (issue 25) puts the wind in the scene as an arrow pointing where it
// blows; a calm world or a garbled value draws none.
TEST(FoxgloveView, TheFireAlertsWindIsAnArrowOfTheScene) {
  FoxgloveView view;
  const int alert = TopicIndex(dds::kFireAlertTopic);
  msg::FireAlert a;
  a.world("agents=4 wind-speed=8 wind-direction=90 forest=20");
  const std::vector<FoxgloveView::Message> scene = view.OnSample(alert, EncodeSample(a), 5);
  ASSERT_EQ(scene.size(), 1u);
  const nlohmann::json j = nlohmann::json::parse(scene[0].data);
  ASSERT_EQ(j.at("entities").size(), 1u);
  const nlohmann::json& arrow = j["entities"][0].at("arrows").at(0);
  EXPECT_EQ(j["entities"][0].at("id"), "wind");
  EXPECT_DOUBLE_EQ(arrow.at("shaft_length").get<double>(), 8.0);
  // Turned 90 degrees about +z: the arrow's +x points along +y.
  EXPECT_NEAR(arrow.at("pose").at("orientation").at("z").get<double>(), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(arrow.at("pose").at("orientation").at("w").get<double>(), std::sqrt(0.5), 1e-12);
  for (const char* world : {"agents=4 wind-speed=0 wind-direction=90", "wind-speed=x",
                            "wind-speed=1e9 wind-direction=0", ""}) {
    a.world(world);
    EXPECT_TRUE(view.OnSample(alert, EncodeSample(a), 6).empty()) << world;
  }
  EXPECT_EQ(view.rejected(), 0);
}

}  // namespace
}  // namespace firefleet::viz
