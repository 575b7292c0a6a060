// World checkpoints: everything fire_server needs to resume an episode after a restart — the
// lattice, the clock, the true poses and the world generator's state. Taken at model-update
// boundaries (when no retardant marks are pending), so no completed model update is lost.
//
// File format (little-endian), version 1:
//   magic "FFWC" | u32 version | u32 episode | u64 seed | i64 tau | i32 t | i64 drops
//   | 4 x u64 rng state | i32 height | i32 width | i32 agents | agents x (i32 x, i32 y)
//   | height*width x u8 cell | u64 FNV-1a checksum of every preceding byte
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "runtime/core/world.h"

namespace firefleet::core {

struct WorldCheckpoint {
  std::uint32_t episode = 0;
  std::uint64_t seed = 0;
  std::int64_t tau = 0;
  std::int32_t t = 0;
  std::int64_t drops = 0;
  std::array<std::uint64_t, 4> rng{};
  std::int32_t height = 0;
  std::int32_t width = 0;
  std::vector<Vec2i> poses;
  std::vector<Tree> cells;
};

// Captures the state of `world`.
WorldCheckpoint CaptureCheckpoint(const World& world, std::uint32_t episode, std::uint64_t seed);

// Puts `world` (built from the same config) back into the checkpointed state. Throws
// firefleet::Error when the checkpoint does not fit the world (size, agent count).
void RestoreCheckpoint(const WorldCheckpoint& checkpoint, World& world);

std::vector<std::uint8_t> SerializeCheckpoint(const WorldCheckpoint& checkpoint);
// Throws firefleet::Error naming what is wrong with a truncated, corrupted or foreign buffer.
WorldCheckpoint DeserializeCheckpoint(std::span<const std::uint8_t> bytes);

// Writes atomically (temporary file, fsync, rename), so a crash leaves the old or the new file.
void SaveCheckpointFile(const std::string& path, const WorldCheckpoint& checkpoint);
WorldCheckpoint LoadCheckpointFile(const std::string& path);

}  // namespace firefleet::core
