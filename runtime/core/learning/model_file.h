// The Q-network model file (.ffm): a versioned little-endian binary with a checksum.
// The byte layout is specified in docs/model_format.md.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "runtime/core/learning/features.h"
#include "runtime/core/learning/mlp.h"

namespace firefleet::learning {

// The 8 bytes every model file starts with.
inline constexpr char kModelMagic[8] = {'F', 'F', 'M', 'A', 'D', 'Q', 'N', '\x1a'};
// The newest format version. Version 2 adds the action rule; a model with the plain argmax
// rule is still written as version 1 (byte for byte the old format), and both versions load.
// Version 3 has version 2's byte layout and is required for action rules that read the
// agent's interval memory (beacon-economy, fire-first), so that older builds reject such a file
// by its version; tank-economy models are still written as version 2.
inline constexpr std::uint32_t kModelVersion = 3;

// How the policy turns the Q-values into a move (docs/model_format.md).
enum class ActionRule : std::uint32_t {
  kArgmax = 0,  // argmax over the 9 moves (ties to the lower index)
  // argmax over the moves allowed by TankEconomyAllows (madqn_policy.h): while the agent's own
  // tank is finite it never stays on, or steps onto its nearest neighbour on, a burning tree.
  kTankEconomy = 1,
  // argmax over the moves allowed by BeaconEconomyAllows (madqn_policy.h): tank-economy with
  // "treated" read from the agent's memory of every heard beacon in the current interval.
  kBeaconEconomy = 2,
  // Fire first (version 3, it reads the same memory): the best-Q move onto a burning tree that
  // FireFirstAllows allows (beacon-economy's memory, the yield part whatever the tank), if
  // there is one; else beacon-economy's steps over that set.
  kFireFirst = 3,
};

// "argmax", "tank-economy", "beacon-economy" or "fire-first".
const char* ActionRuleName(ActionRule rule);
// Parses "argmax", "tank-economy", "beacon-economy" or "fire-first"; throws firefleet::Error
// otherwise.
ActionRule ParseActionRule(const std::string& name);

// A trained Q-network and what it expects as input.
struct QModel {
  FeatureLayout layout = FeatureLayout::kPaper;
  int camera_h = 3;
  int camera_w = 3;
  Mlp net{std::vector<int>{core::kFeatureSize3x3, core::kNumMoves}};
  ActionRule action_rule = ActionRule::kArgmax;
  // Free text stored with the model (how it was trained); at most 64 KiB.
  std::string notes;
};

// The file image of `model`. Throws firefleet::Error if the network's input is not the
// layout's feature size or its output is not 9 Q-values.
std::vector<std::uint8_t> SerializeModel(const QModel& model);

// Parses a file image. Any truncation, bad magic, unknown version, inconsistent architecture
// or feature layout, checksum mismatch, trailing bytes or non-finite weight throws one
// firefleet::Error whose message starts with "model file <name>: ".
QModel ParseModel(std::span<const std::uint8_t> bytes, const std::string& name);

// Writes the model atomically (temporary file + rename). Throws firefleet::Error on I/O errors.
void SaveModel(const std::string& path, const QModel& model);
// Reads and parses a model file; throws firefleet::Error as ParseModel does, or when the file
// cannot be read.
QModel LoadModel(const std::string& path);

// Path of the shipped default model: <share>/models/madqn_default.ffm when installed, else
// <source root>/models/madqn_default.ffm (runtime/core/data_paths.h).
std::string DefaultModelPath();

}  // namespace firefleet::learning
