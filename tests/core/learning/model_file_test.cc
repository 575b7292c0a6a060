// Model files: round trip, and one clear error for every kind of damage.
#include "runtime/core/learning/model_file.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>

#include "runtime/core/bytes.h"
#include "runtime/core/check.h"

namespace firefleet::learning {
namespace {

QModel SmallModel(FeatureLayout layout = FeatureLayout::kPaper) {
  QModel m;
  m.layout = layout;
  m.net = Mlp({FeatureSize(layout, 3, 3), 6, 5, 9});
  core::Rng rng(3);
  m.net.Initialize(rng);
  m.notes = "test model";
  return m;
}

// Parses `bytes` and returns the error message (empty if it parsed).
std::string ErrorOf(const std::vector<std::uint8_t>& bytes) {
  try {
    ParseModel(bytes, "m.ffm");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Loads `path` and returns the error message (empty if it loaded).
std::string ErrorOfLoad(const std::string& path) {
  try {
    LoadModel(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Rewrites the trailing checksum so that a deliberate header edit is not caught as corruption.
void Reseal(std::vector<std::uint8_t>& b) {
  const std::uint64_t h = core::Fnv1a64(std::span<const std::uint8_t>(b).first(b.size() - 8));
  std::memcpy(b.data() + b.size() - 8, &h, 8);
}

void PutU32(std::vector<std::uint8_t>& b, size_t offset, std::uint32_t v) {
  std::memcpy(b.data() + offset, &v, 4);
}

// Header offsets (docs/model_format.md).
constexpr size_t kVersionAt = 8;
constexpr size_t kLayoutAt = 12;
constexpr size_t kFeaturesAt = 16;
constexpr size_t kActionsAt = 28;
constexpr size_t kFirstSizeAt = 40;

TEST(ModelFile, RoundTripIsExact) {
  for (const FeatureLayout layout :
       {FeatureLayout::kPaper, FeatureLayout::kExtended, FeatureLayout::kExtendedTank}) {
    const QModel m = SmallModel(layout);
    const QModel back = ParseModel(SerializeModel(m), "m.ffm");
    EXPECT_EQ(back.layout, layout);
    EXPECT_EQ(back.camera_h, 3);
    EXPECT_EQ(back.camera_w, 3);
    EXPECT_EQ(back.net.sizes(), m.net.sizes());
    EXPECT_TRUE(std::equal(m.net.params().begin(), m.net.params().end(), back.net.params().begin()));
    EXPECT_EQ(back.notes, "test model");
  }
}

TEST(ModelFile, SaveAndLoadThroughTheFileSystem) {
  const std::string path = ::testing::TempDir() + "/roundtrip.ffm";
  const QModel m = SmallModel();
  SaveModel(path, m);
  const QModel back = LoadModel(path);
  EXPECT_TRUE(std::equal(m.net.params().begin(), m.net.params().end(), back.net.params().begin()));
  std::remove(path.c_str());
  EXPECT_NE(std::string(ErrorOfLoad(path)).find("cannot open"), std::string::npos);
}

TEST(ModelFile, EveryTruncationFailsWithOneClearError) {
  const std::vector<std::uint8_t> bytes = SerializeModel(SmallModel());
  for (size_t n = 0; n < bytes.size(); ++n) {
    const std::string e = ErrorOf({bytes.begin(), bytes.begin() + n});
    ASSERT_NE(e.find("model file m.ffm: "), std::string::npos) << n << " bytes: " << e;
    ASSERT_TRUE(e.find("truncated") != std::string::npos) << n << " bytes: " << e;
  }
}

TEST(ModelFile, EveryFlippedByteIsDetected) {
  const std::vector<std::uint8_t> bytes = SerializeModel(SmallModel());
  for (size_t i = 0; i < bytes.size(); ++i) {
    std::vector<std::uint8_t> b = bytes;
    b[i] ^= 0x10;
    const std::string e = ErrorOf(b);
    ASSERT_NE(e.find("model file m.ffm: "), std::string::npos) << "byte " << i << ": " << e;
  }
  std::vector<std::uint8_t> b = bytes;
  b[b.size() / 2] ^= 0x01;  // inside the weights
  EXPECT_NE(ErrorOf(b).find("checksum mismatch"), std::string::npos);
}

TEST(ModelFile, BadMagicVersionAndTrailingBytes) {
  std::vector<std::uint8_t> b = SerializeModel(SmallModel());
  std::vector<std::uint8_t> magic = b;
  magic[0] = 'X';
  EXPECT_NE(ErrorOf(magic).find("bad magic"), std::string::npos);
  std::vector<std::uint8_t> version = b;
  PutU32(version, kVersionAt, 4);
  Reseal(version);
  EXPECT_NE(ErrorOf(version).find("version 4 is not supported"), std::string::npos);
  std::vector<std::uint8_t> trailing = b;
  trailing.push_back(0);
  EXPECT_NE(ErrorOf(trailing).find("unexpected bytes"), std::string::npos);
}

TEST(ModelFile, MismatchedArchitectureIsRejected) {
  const std::vector<std::uint8_t> b = SerializeModel(SmallModel(FeatureLayout::kPaper));
  std::vector<std::uint8_t> layout = b;
  PutU32(layout, kLayoutAt, 2);  // claims the 35-float extended layout for a 14-input net
  Reseal(layout);
  EXPECT_NE(ErrorOf(layout).find("does not match layout extended"), std::string::npos);
  std::vector<std::uint8_t> unknown = b;
  PutU32(unknown, kLayoutAt, 77);
  Reseal(unknown);
  EXPECT_NE(ErrorOf(unknown).find("unknown feature layout id 77"), std::string::npos);
  std::vector<std::uint8_t> input = b;
  PutU32(input, kFirstSizeAt, 15);
  Reseal(input);
  EXPECT_NE(ErrorOf(input).find("network input 15"), std::string::npos);
  std::vector<std::uint8_t> actions = b;
  PutU32(actions, kActionsAt, 8);
  Reseal(actions);
  EXPECT_NE(ErrorOf(actions).find("actions, expected 9"), std::string::npos);
  std::vector<std::uint8_t> features = b;
  PutU32(features, kFeaturesAt, 13);
  Reseal(features);
  EXPECT_NE(ErrorOf(features).find("feature size 13"), std::string::npos);
}

// Version 2 = version 1 + the action rule (u32) after the activation id.
constexpr size_t kActionRuleAt = 36;

QModel EconomyModel() {
  QModel m = SmallModel(FeatureLayout::kExtendedTank);
  m.action_rule = ActionRule::kTankEconomy;
  return m;
}

TEST(ModelFile, ArgmaxModelsAreStillWrittenAsVersion1) {
  const std::vector<std::uint8_t> v1 = SerializeModel(SmallModel(FeatureLayout::kExtended));
  std::uint32_t version = 0;
  std::memcpy(&version, v1.data() + kVersionAt, 4);
  EXPECT_EQ(version, 1u);
  EXPECT_EQ(ParseModel(v1, "m.ffm").action_rule, ActionRule::kArgmax);
  const std::vector<std::uint8_t> v2 = SerializeModel(EconomyModel());
  std::memcpy(&version, v2.data() + kVersionAt, 4);
  EXPECT_EQ(version, 2u);
  EXPECT_EQ(v2.size(), SerializeModel(SmallModel(FeatureLayout::kExtendedTank)).size() + 4);
}

TEST(ModelFile, ThePreviousShippedModelStillLoads) {
  // models/madqn_default.ffm as shipped before the tank layout (version 1, layout 2, 35-64-64-9).
  const QModel old = LoadModel(std::string(FIREFLEET_SOURCE_ROOT) +
                               "/tests/core/learning/data/madqn_v1_extended.ffm");
  EXPECT_EQ(old.layout, FeatureLayout::kExtended);
  EXPECT_EQ(old.action_rule, ActionRule::kArgmax);
  EXPECT_EQ(old.net.sizes(), (std::vector<int>{35, 64, 64, 9}));
}

TEST(ModelFile, Version2RoundTripKeepsTheActionRule) {
  const QModel m = EconomyModel();
  const std::vector<std::uint8_t> b = SerializeModel(m);
  const QModel back = ParseModel(b, "m.ffm");
  EXPECT_EQ(back.action_rule, ActionRule::kTankEconomy);
  EXPECT_EQ(back.layout, FeatureLayout::kExtendedTank);
  EXPECT_EQ(back.net.sizes(), m.net.sizes());
  EXPECT_TRUE(std::equal(m.net.params().begin(), m.net.params().end(), back.net.params().begin()));
  for (size_t n = 0; n < b.size(); ++n) {
    ASSERT_NE(ErrorOf({b.begin(), b.begin() + n}).find("truncated"), std::string::npos) << n;
  }
  for (size_t i = 0; i < b.size(); ++i) {
    std::vector<std::uint8_t> c = b;
    c[i] ^= 0x10;
    ASSERT_NE(ErrorOf(c).find("model file m.ffm: "), std::string::npos) << "byte " << i;
  }
  std::vector<std::uint8_t> rule = b;
  PutU32(rule, kActionRuleAt, 9);
  Reseal(rule);
  EXPECT_NE(ErrorOf(rule).find("unknown action rule id 9"), std::string::npos);
  EXPECT_EQ(ParseActionRule("tank-economy"), ActionRule::kTankEconomy);
  EXPECT_STREQ(ActionRuleName(ActionRule::kArgmax), "argmax");
  EXPECT_THROW(ParseActionRule("mask"), Error);
}

TEST(ModelFile, BeaconEconomyIsVersion3AndTheRuleMustMatchTheVersion) {
  QModel m = SmallModel(FeatureLayout::kExtended);
  m.action_rule = ActionRule::kBeaconEconomy;
  const std::vector<std::uint8_t> b = SerializeModel(m);
  std::uint32_t version = 0;
  std::memcpy(&version, b.data() + kVersionAt, 4);
  EXPECT_EQ(version, 3u);
  QModel tank = m;
  tank.action_rule = ActionRule::kTankEconomy;
  EXPECT_EQ(b.size(), SerializeModel(tank).size());  // version 2's byte layout
  EXPECT_EQ(ParseModel(b, "m.ffm").action_rule, ActionRule::kBeaconEconomy);
  for (size_t n = 0; n < b.size(); ++n) {
    ASSERT_NE(ErrorOf({b.begin(), b.begin() + n}).find("truncated"), std::string::npos) << n;
  }
  // A version 2 file cannot carry the memory rule, nor a version 3 file the older rules.
  std::vector<std::uint8_t> v2 = b;
  PutU32(v2, kVersionAt, 2);
  Reseal(v2);
  EXPECT_NE(ErrorOf(v2).find("action rule id 2 does not belong in format version 2"),
            std::string::npos);
  std::vector<std::uint8_t> v3 = SerializeModel(EconomyModel());
  PutU32(v3, kVersionAt, 3);
  Reseal(v3);
  EXPECT_NE(ErrorOf(v3).find("action rule id 1 does not belong in format version 3"),
            std::string::npos);
  EXPECT_EQ(ParseActionRule("beacon-economy"), ActionRule::kBeaconEconomy);
  EXPECT_STREQ(ActionRuleName(ActionRule::kBeaconEconomy), "beacon-economy");
  // fire-first reads the same memory: version 3 too, and not in a version 2 file.
  QModel fire = m;
  fire.action_rule = ActionRule::kFireFirst;
  std::vector<std::uint8_t> f = SerializeModel(fire);
  std::memcpy(&version, f.data() + kVersionAt, 4);
  EXPECT_EQ(version, 3u);
  EXPECT_EQ(ParseModel(f, "m.ffm").action_rule, ActionRule::kFireFirst);
  PutU32(f, kVersionAt, 2);
  Reseal(f);
  EXPECT_NE(ErrorOf(f).find("action rule id 3 does not belong in format version 2"),
            std::string::npos);
  EXPECT_EQ(ParseActionRule("fire-first"), ActionRule::kFireFirst);
  EXPECT_STREQ(ActionRuleName(ActionRule::kFireFirst), "fire-first");
}

TEST(ModelFile, NonFiniteWeightsAreRejected) {
  QModel m = SmallModel();
  m.net.params()[3] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(ErrorOf(SerializeModel(m)).find("non-finite weight"), std::string::npos);
}

TEST(ModelFile, SerializeRefusesAnInconsistentModel) {
  QModel m = SmallModel();
  m.net = Mlp({10, 4, 9});
  EXPECT_THROW(SerializeModel(m), Error);
}

}  // namespace
}  // namespace firefleet::learning
