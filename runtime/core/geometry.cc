#include "runtime/core/geometry.h"

namespace firefleet::core {

std::string_view MoveName(Move m) {
  static constexpr std::string_view kNames[kNumMoves] = {
      "up-left", "up", "up-right", "left", "stay", "right", "down-left", "down", "down-right"};
  return kNames[Index(m)];
}

}  // namespace firefleet::core
