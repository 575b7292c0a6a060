// The other agents heard on the radio (beacons) and the nearest of them (SPEC §2's nearest-agent
// beacon): one query, or every agent's at once on a grid.
#pragma once

#include <algorithm>
#include <cstdlib>
#include <optional>
#include <span>
#include <vector>

#include "runtime/core/geometry.h"

namespace firefleet::core {

// Another agent heard on the radio.
struct Beacon {
  int id = 0;
  Vec2i p;
};

// The nearest other agent (Euclidean; ties to the lower id), or nullopt if there is none.
std::optional<Beacon> NearestAgent(int self_id, Vec2i p, std::span<const Beacon> beacons);

// Beacons bucketed on a square grid over their bounding box (counting sort; the vectors are
// reused across Build calls, so no allocation once grown). Bucket (bx, by) covers agent-frame
// x in [x0 + bx * side, x0 + (bx + 1) * side) and likewise y.
class BeaconGrid {
 public:
  // Buckets `beacons` with a side of at least `side` (doubled until there are at most about 4
  // buckets per beacon). `beacons` must outlive the queries.
  void Build(std::span<const Beacon> beacons, long long side);
  long long side() const { return side_; }
  int width() const { return bw_; }
  int height() const { return bh_; }
  // The bucket column / row of an agent-frame coordinate (may lie outside [0, width/height)).
  int BucketX(int x) const { return static_cast<int>(FloorDiv(static_cast<long long>(x) - x0_)); }
  int BucketY(int y) const { return static_cast<int>(FloorDiv(static_cast<long long>(y) - y0_)); }
  // Indices (into the beacons of Build) of the beacons in bucket (bx, by), both in range.
  std::span<const int> Bucket(int bx, int by) const {
    const int k = by * bw_ + bx;
    return std::span<const int>(order_).subspan(start_[k], start_[k + 1] - start_[k]);
  }
  // The same beacons themselves (copies, contiguous in bucket order): BucketBeacons(bx, by)[j]
  // is the beacon at index Bucket(bx, by)[j].
  std::span<const Beacon> BucketBeacons(int bx, int by) const {
    const int k = by * bw_ + bx;
    return std::span<const Beacon>(sorted_).subspan(start_[k], start_[k + 1] - start_[k]);
  }
  // Calls visit(index) for every beacon within Chebyshev distance `reach` of p, bucket by
  // bucket (not in index order).
  template <class Visit>
  void ForEachNear(Vec2i p, int reach, Visit visit) const {
    if (beacons_.empty()) return;
    const int bx0 = std::max(0, BucketX(p.x - reach)), bx1 = std::min(bw_ - 1, BucketX(p.x + reach));
    const int by0 = std::max(0, BucketY(p.y - reach)), by1 = std::min(bh_ - 1, BucketY(p.y + reach));
    for (int by = by0; by <= by1; ++by) {
      for (int bx = bx0; bx <= bx1; ++bx) {
        const std::span<const int> index = Bucket(bx, by);
        const std::span<const Beacon> bucket = BucketBeacons(bx, by);
        for (std::size_t j = 0; j < bucket.size(); ++j) {
          const Vec2i q = bucket[j].p;
          if (std::abs(q.x - p.x) <= reach && std::abs(q.y - p.y) <= reach) visit(index[j]);
        }
      }
    }
  }

 private:
  long long FloorDiv(long long d) const { return d >= 0 ? d / side_ : -((-d + side_ - 1) / side_); }

  std::span<const Beacon> beacons_;
  long long side_ = 1;
  int x0_ = 0;
  int y0_ = 0;
  int bw_ = 0;
  int bh_ = 0;
  std::vector<int> order_;  // beacon indices sorted by bucket
  std::vector<Beacon> sorted_;  // beacons[order_[j]]
  std::vector<int> start_;  // first index in order_ of each bucket (buckets + 1 entries)
};

// Scratch space of NearestAgents, reused across calls (no allocation once grown).
struct NearestScratch {
  BeaconGrid grid;
  std::vector<long long> best_d2;
  std::vector<int> best;
};

// NearestAgents tries every pair up to this many beacons and uses the grid above it (at 50
// agents the pairs took 5.7 ms a heuristic episode against 6.9 with the grid; at 100 the two
// were within noise, 12.3-13.4 ms).
inline constexpr int kNearestPairsUpTo = 64;

// NearestAgent for every beacon at once (beacon i's own id is beacons[i].id; ids distinct):
// out[i] = NearestAgent(beacons[i].id, beacons[i].p, beacons), ties included. The beacons go
// into a grid of about one beacon per bucket over their bounding box; each query searches
// rings of buckets outwards and stops once no unvisited bucket can hold a point as near as the
// best. O(C) per step for a fleet spread over its box, instead of O(C^2); fleets of up to
// kNearestPairsUpTo compare every pair once instead.
void NearestAgents(std::span<const Beacon> beacons, NearestScratch& scratch,
                   std::vector<std::optional<Beacon>>& out);

}  // namespace firefleet::core
