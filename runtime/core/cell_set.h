// A set of lattice cells for hot loops: O(1) insert, lookup and clear, no allocation once grown.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "runtime/core/geometry.h"

namespace firefleet::core {

// A set of cells with O(1) insert, lookup and clear (open addressing; the slots of earlier
// generations read empty, so Clear does not touch them). Allocates only while it grows past its
// largest size so far.
class CellSet {
 public:
  // Removes every cell.
  void Clear() {
    cells_.clear();
    if (++generation_ == 0) {  // the stamps wrapped: forget them for real
      std::fill(slots_.begin(), slots_.end(), Slot{});
      generation_ = 1;
    }
  }
  // Adds `c`; false if it was there already.
  bool Insert(Vec2i c);
  bool Contains(Vec2i c) const;
  // The cells in insertion order.
  std::span<const Vec2i> cells() const { return cells_; }

 private:
  struct Slot {
    std::uint32_t generation = 0;  // the slot is used when this is the set's generation
    std::uint32_t index = 0;       // into cells_
  };
  std::size_t Home(Vec2i c) const {
    std::uint64_t h = static_cast<std::uint32_t>(c.x) * 0x9E3779B97F4A7C15ULL ^
                      static_cast<std::uint32_t>(c.y) * 0xC2B2AE3D27D4EB4FULL;
    h ^= h >> 29;
    return static_cast<std::size_t>(h) & (slots_.size() - 1);
  }
  void Grow();

  std::vector<Vec2i> cells_;
  std::vector<Slot> slots_;  // a power of two, at least twice cells_.size()
  std::uint32_t generation_ = 1;
};

}  // namespace firefleet::core
