#include "runtime/core/cell_set.h"

#include <algorithm>

namespace firefleet::core {

bool CellSet::Contains(Vec2i c) const {
  if (slots_.empty()) return false;
  for (std::size_t i = Home(c);; i = (i + 1) & (slots_.size() - 1)) {
    const Slot& s = slots_[i];
    if (s.generation != generation_) return false;
    if (cells_[s.index] == c) return true;
  }
}

bool CellSet::Insert(Vec2i c) {
  if (2 * (cells_.size() + 1) > slots_.size()) Grow();
  for (std::size_t i = Home(c);; i = (i + 1) & (slots_.size() - 1)) {
    Slot& s = slots_[i];
    if (s.generation != generation_) {
      s = {generation_, static_cast<std::uint32_t>(cells_.size())};
      cells_.push_back(c);
      return true;
    }
    if (cells_[s.index] == c) return false;
  }
}

void CellSet::Grow() {
  slots_.assign(std::max<std::size_t>(64, 2 * slots_.size()), Slot{});
  generation_ = 1;
  for (std::size_t k = 0; k < cells_.size(); ++k) {
    std::size_t i = Home(cells_[k]);
    while (slots_[i].generation == generation_) i = (i + 1) & (slots_.size() - 1);
    slots_[i] = {generation_, static_cast<std::uint32_t>(k)};
  }
}

}  // namespace firefleet::core
