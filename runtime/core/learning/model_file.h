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
// The only format version this build reads and writes.
inline constexpr std::uint32_t kModelVersion = 1;

// A trained Q-network and what it expects as input.
struct QModel {
  FeatureLayout layout = FeatureLayout::kPaper;
  int camera_h = 3;
  int camera_w = 3;
  Mlp net{std::vector<int>{core::kFeatureSize3x3, core::kNumMoves}};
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

// FNV-1a 64 of `bytes` (the model file checksum).
std::uint64_t Fnv1a64(std::span<const std::uint8_t> bytes);

// Path of the shipped default model: <source root>/models/madqn_default.ffm.
std::string DefaultModelPath();

}  // namespace firefleet::learning
