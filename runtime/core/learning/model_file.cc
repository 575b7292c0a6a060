#include "runtime/core/learning/model_file.h"

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>

#include "runtime/core/bytes.h"
#include "runtime/core/check.h"
#include "runtime/core/enum_names.h"
#include "runtime/core/data_paths.h"

namespace firefleet::learning {

namespace {

static_assert(std::endian::native == std::endian::little, "model files are little-endian");

constexpr std::uint32_t kActivationRelu = 1;  // ReLU hidden layers, linear output
constexpr std::uint32_t kMaxLayers = 16;
constexpr std::uint32_t kMaxWidth = 1 << 16;
constexpr std::uint32_t kMaxNotes = 1 << 16;

}  // namespace


namespace {
constexpr core::EnumName<ActionRule> kActionRules[] = {
    {ActionRule::kArgmax, "argmax"},
    {ActionRule::kTankEconomy, "tank-economy"},
    {ActionRule::kBeaconEconomy, "beacon-economy"},
    {ActionRule::kFireFirst, "fire-first"}};
}  // namespace

const char* ActionRuleName(ActionRule rule) { return core::NameOf<ActionRule>(kActionRules, rule); }

ActionRule ParseActionRule(const std::string& name) {
  return core::ParseName<ActionRule>(kActionRules, name, "action rule");
}

std::string DefaultModelPath() {
  return core::FindSharedFile("models/madqn_default.ffm", "models/madqn_default.ffm");
}

std::vector<std::uint8_t> SerializeModel(const QModel& model) {
  const std::vector<int>& sizes = model.net.sizes();
  const int features = FeatureSize(model.layout, model.camera_h, model.camera_w);
  FIREFLEET_THROW_UNLESS(sizes.front() == features, "model: network input ", sizes.front(),
                         " != ", features, " features of layout ", FeatureLayoutName(model.layout));
  FIREFLEET_THROW_UNLESS(sizes.back() == core::kNumMoves, "model: network output ", sizes.back(),
                         " != ", core::kNumMoves, " moves");
  FIREFLEET_THROW_UNLESS(model.notes.size() <= kMaxNotes, "model: notes longer than ", kMaxNotes);
  // The oldest version that can hold the rule: argmax 1, tank-economy 2, the memory rules
  // (beacon-economy, fire-first) 3.
  const std::uint32_t version = model.action_rule == ActionRule::kArgmax         ? 1
                                : model.action_rule == ActionRule::kTankEconomy ? 2
                                                                                : 3;
  const bool v2 = version >= 2;
  core::ByteWriter w;
  w.PutRaw(kModelMagic, sizeof kModelMagic);
  w.Put<std::uint32_t>(version);
  w.Put<std::uint32_t>(static_cast<std::uint32_t>(model.layout));
  w.Put<std::uint32_t>(static_cast<std::uint32_t>(features));
  w.Put<std::uint32_t>(static_cast<std::uint32_t>(model.camera_h));
  w.Put<std::uint32_t>(static_cast<std::uint32_t>(model.camera_w));
  w.Put<std::uint32_t>(static_cast<std::uint32_t>(core::kNumMoves));
  w.Put<std::uint32_t>(kActivationRelu);
  if (v2) w.Put<std::uint32_t>(static_cast<std::uint32_t>(model.action_rule));
  w.Put<std::uint32_t>(static_cast<std::uint32_t>(sizes.size()));
  for (const int s : sizes) w.Put<std::uint32_t>(static_cast<std::uint32_t>(s));
  w.Put<std::uint64_t>(static_cast<std::uint64_t>(model.net.num_params()));
  w.Put<std::uint32_t>(static_cast<std::uint32_t>(model.notes.size()));
  w.PutRaw(model.notes.data(), model.notes.size());
  const std::span<const float> params = model.net.params();
  w.PutRaw(params.data(), params.size_bytes());
  w.Put<std::uint64_t>(core::Fnv1a64(w.bytes()));
  return std::move(w.bytes());
}

QModel ParseModel(std::span<const std::uint8_t> bytes, const std::string& name) {
  core::ByteReader r(bytes, "model file " + name);
  char magic[sizeof kModelMagic];
  r.GetRaw(magic, sizeof magic, "the magic number");
  FIREFLEET_THROW_UNLESS(std::memcmp(magic, kModelMagic, sizeof magic) == 0, "model file ", name,
                         ": not a firefleet model (bad magic number)");
  const std::uint32_t version = r.Get<std::uint32_t>("the version");
  FIREFLEET_THROW_UNLESS(version >= 1 && version <= kModelVersion, "model file ", name,
                         ": format version ", version,
                         " is not supported (this build reads versions 1 to ", kModelVersion, ")");
  const std::uint32_t layout_id = r.Get<std::uint32_t>("the feature layout");
  const std::uint32_t features = r.Get<std::uint32_t>("the feature size");
  const std::uint32_t camera_h = r.Get<std::uint32_t>("the camera height");
  const std::uint32_t camera_w = r.Get<std::uint32_t>("the camera width");
  const std::uint32_t actions = r.Get<std::uint32_t>("the action count");
  const std::uint32_t activation = r.Get<std::uint32_t>("the activation");
  const std::uint32_t rule = version >= 2 ? r.Get<std::uint32_t>("the action rule") : 0;
  const std::uint32_t num_sizes = r.Get<std::uint32_t>("the layer count");
  FIREFLEET_THROW_UNLESS(num_sizes >= 2 && num_sizes <= kMaxLayers + 1, "model file ", name,
                         ": bad layer count ", num_sizes);
  std::vector<int> sizes(num_sizes);
  for (std::uint32_t i = 0; i < num_sizes; ++i) {
    const std::uint32_t s = r.Get<std::uint32_t>("the layer sizes");
    FIREFLEET_THROW_UNLESS(s >= 1 && s <= kMaxWidth, "model file ", name, ": layer ", i,
                           " has bad size ", s);
    sizes[i] = static_cast<int>(s);
  }
  const std::uint64_t num_params = r.Get<std::uint64_t>("the parameter count");
  const std::uint32_t notes_size = r.Get<std::uint32_t>("the notes length");
  FIREFLEET_THROW_UNLESS(notes_size <= kMaxNotes, "model file ", name, ": notes length ",
                         notes_size, " exceeds ", kMaxNotes);
  // Total size the header announces; check it before touching the payload.
  const std::uint64_t expected = r.pos() + notes_size + num_params * sizeof(float) + 8;
  FIREFLEET_THROW_UNLESS(num_params < (1ULL << 32) && bytes.size() >= expected, "model file ",
                         name, ": truncated (", bytes.size(), " bytes, the header announces ",
                         expected, ")");
  FIREFLEET_THROW_UNLESS(bytes.size() == expected, "model file ", name, ": ",
                         bytes.size() - expected, " unexpected bytes after the checksum");
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + expected - 8, 8);
  const std::uint64_t actual = core::Fnv1a64(bytes.first(expected - 8));
  FIREFLEET_THROW_UNLESS(stored == actual, "model file ", name,
                         ": checksum mismatch (the file is corrupted)");

  // Semantics: the architecture must agree with the declared feature layout and action set.
  FIREFLEET_THROW_UNLESS(IsKnownFeatureLayout(layout_id), "model file ", name,
                         ": unknown feature layout id ", layout_id);
  const auto layout = static_cast<FeatureLayout>(layout_id);
  FIREFLEET_THROW_UNLESS(camera_h >= 1 && camera_h <= core::kMaxCameraSide && camera_h % 2 == 1 &&
                             camera_w >= 1 && camera_w <= core::kMaxCameraSide && camera_w % 2 == 1,
                         "model file ", name, ": bad camera ", camera_h, " x ", camera_w);
  const int want = FeatureSize(layout, static_cast<int>(camera_h), static_cast<int>(camera_w));
  FIREFLEET_THROW_UNLESS(static_cast<int>(features) == want, "model file ", name,
                         ": feature size ", features, " does not match layout ",
                         FeatureLayoutName(layout), " with a ", camera_h, " x ", camera_w,
                         " camera (", want, ")");
  FIREFLEET_THROW_UNLESS(sizes.front() == want, "model file ", name, ": network input ",
                         sizes.front(), " does not match the feature size ", want);
  FIREFLEET_THROW_UNLESS(actions == core::kNumMoves && sizes.back() == core::kNumMoves,
                         "model file ", name, ": network has ", sizes.back(), " outputs for ",
                         actions, " actions, expected ", core::kNumMoves);
  FIREFLEET_THROW_UNLESS(activation == kActivationRelu, "model file ", name,
                         ": unknown activation id ", activation);
  FIREFLEET_THROW_UNLESS(rule <= static_cast<std::uint32_t>(ActionRule::kFireFirst),
                         "model file ", name, ": unknown action rule id ", rule);
  // Version 2 files predate the interval memory; version 3 is what a file of a memory rule
  // (beacon-economy, fire-first) is.
  FIREFLEET_THROW_UNLESS((rule >= static_cast<std::uint32_t>(ActionRule::kBeaconEconomy)) ==
                             (version == 3),
                         "model file ", name, ": action rule id ", rule,
                         " does not belong in format version ", version);
  QModel model;
  model.action_rule = static_cast<ActionRule>(rule);
  model.layout = layout;
  model.camera_h = static_cast<int>(camera_h);
  model.camera_w = static_cast<int>(camera_w);
  model.net = Mlp(sizes);
  FIREFLEET_THROW_UNLESS(static_cast<std::uint64_t>(model.net.num_params()) == num_params,
                         "model file ", name, ": ", num_params,
                         " parameters stored, the architecture needs ", model.net.num_params());
  model.notes.resize(notes_size);
  r.GetRaw(model.notes.data(), notes_size, "the notes");
  std::span<float> params = model.net.params();
  r.GetRaw(params.data(), params.size_bytes(), "the weights");
  for (const float p : params) {
    FIREFLEET_THROW_UNLESS(std::isfinite(p), "model file ", name, ": non-finite weight");
  }
  return model;
}

void SaveModel(const std::string& path, const QModel& model) {
  const std::vector<std::uint8_t> bytes = SerializeModel(model);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    FIREFLEET_THROW_UNLESS(out.good(), "cannot write model file ", tmp);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    out.close();
    FIREFLEET_THROW_UNLESS(out.good(), "error writing model file ", tmp);
  }
  FIREFLEET_THROW_UNLESS(std::rename(tmp.c_str(), path.c_str()) == 0, "cannot rename ", tmp,
                         " to ", path);
}

QModel LoadModel(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  FIREFLEET_THROW_UNLESS(in.good(), "model file ", path, ": cannot open it");
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                        std::istreambuf_iterator<char>());
  return ParseModel(bytes, path);
}

}  // namespace firefleet::learning
