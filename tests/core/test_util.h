// Helpers for building small, hand-made worlds in tests.
#pragma once

#include <string>
#include <vector>

#include "runtime/core/agent.h"
#include "runtime/core/forest.h"

namespace firefleet::core::testing {

// A forest drawn as text, one string per row (top row first): '.' healthy, 'F' on fire,
// 'B' burnt.
inline Forest ForestFromRows(const std::vector<std::string>& rows, double p_spread = 0.2763,
                             double beta = 0.9048, double delta_beta = 0.54289) {
  ForestParams params;
  params.height = static_cast<int>(rows.size());
  params.width = static_cast<int>(rows.at(0).size());
  params.p_spread = p_spread;
  params.beta = beta;
  params.delta_beta = delta_beta;
  std::vector<Tree> cells;
  for (const std::string& row : rows) {
    for (const char ch : row) {
      cells.push_back(ch == 'F' ? Tree::kOnFire : ch == 'B' ? Tree::kBurnt : Tree::kHealthy);
    }
  }
  Forest forest(params, {});
  forest.Restore(cells, 0);
  return forest;
}

// A 3 x 3 image from three strings (top row first), same letters as ForestFromRows.
inline Image ImageFromRows(const std::vector<std::string>& rows) {
  Image img;
  img.h = 3;
  img.w = 3;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const char ch = rows.at(r).at(c);
      img.pixels[r * 3 + c] =
          ch == 'F' ? Tree::kOnFire : ch == 'B' ? Tree::kBurnt : Tree::kHealthy;
    }
  }
  return img;
}

}  // namespace firefleet::core::testing
