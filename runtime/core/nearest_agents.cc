#include "runtime/core/nearest_agents.h"

#include <algorithm>

namespace firefleet::core {

std::optional<Beacon> NearestAgent(int self_id, Vec2i p, std::span<const Beacon> beacons) {
  std::optional<Beacon> best;
  long long best_d2 = 0;
  for (const Beacon& b : beacons) {
    if (b.id == self_id) continue;
    const long long d2 = DistanceSquared(p, b.p);
    if (!best || d2 < best_d2 || (d2 == best_d2 && b.id < best->id)) {
      best = b;
      best_d2 = d2;
    }
  }
  return best;
}

void BeaconGrid::Build(std::span<const Beacon> beacons, long long side) {
  beacons_ = beacons;
  const int n = static_cast<int>(beacons.size());
  if (n == 0) {
    bw_ = bh_ = 0;
    return;
  }
  int x0 = beacons[0].p.x, x1 = x0, y0 = beacons[0].p.y, y1 = y0;
  for (const Beacon& b : beacons) {
    x0 = std::min(x0, b.p.x);
    x1 = std::max(x1, b.p.x);
    y0 = std::min(y0, b.p.y);
    y1 = std::max(y1, b.p.y);
  }
  x0_ = x0;
  y0_ = y0;
  const long long w = static_cast<long long>(x1) - x0 + 1;
  const long long h = static_cast<long long>(y1) - y0 + 1;
  long long g = std::max(1LL, side);
  while ((w + g - 1) / g * ((h + g - 1) / g) > 4LL * n) g *= 2;
  side_ = g;
  bw_ = static_cast<int>((w + g - 1) / g);
  bh_ = static_cast<int>((h + g - 1) / g);
  // Counting sort of the beacon indices by bucket: bucket k holds order[start[k] .. start[k+1]).
  const int buckets = bw_ * bh_;
  start_.assign(static_cast<std::size_t>(buckets) + 1, 0);
  const auto bucket_of = [&](const Beacon& b) { return BucketY(b.p.y) * bw_ + BucketX(b.p.x); };
  for (const Beacon& b : beacons) ++start_[bucket_of(b) + 1];
  for (int k = 0; k < buckets; ++k) start_[k + 1] += start_[k];
  order_.resize(n);
  for (int i = 0; i < n; ++i) order_[start_[bucket_of(beacons[i])]++] = i;  // start[k] -> its end
  for (int k = buckets; k >= 1; --k) start_[k] = start_[k - 1];              // back to the firsts
  start_[0] = 0;
  sorted_.resize(n);
  for (int j = 0; j < n; ++j) sorted_[j] = beacons[order_[j]];
}

void NearestAgents(std::span<const Beacon> beacons, NearestScratch& scratch,
                   std::vector<std::optional<Beacon>>& out) {
  const int n = static_cast<int>(beacons.size());
  out.assign(n, std::nullopt);
  if (n < 2) return;
  if (n <= kNearestPairsUpTo) {
    // Small fleets: every pair once (the nearest is the least (distance, id), whatever the order
    // the candidates come in), cheaper than building a grid.
    std::vector<long long>& best_d2 = scratch.best_d2;
    std::vector<int>& best = scratch.best;
    best_d2.resize(n);
    best.assign(n, -1);
    const auto offer = [&](int i, int j, long long d2) {
      if (best[i] < 0 || d2 < best_d2[i] || (d2 == best_d2[i] && beacons[j].id < beacons[best[i]].id)) {
        best[i] = j;
        best_d2[i] = d2;
      }
    };
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        const long long d2 = DistanceSquared(beacons[i].p, beacons[j].p);
        offer(i, j, d2);
        offer(j, i, d2);
      }
    }
    for (int i = 0; i < n; ++i) out[i] = beacons[best[i]];
    return;
  }
  // About one beacon per bucket (at most ~4n buckets).
  BeaconGrid& grid = scratch.grid;
  grid.Build(beacons, 1);
  const long long g = grid.side();
  const int bw = grid.width();
  const int bh = grid.height();
  for (int i = 0; i < n; ++i) {
    const Beacon& self = beacons[i];
    const int bx = grid.BucketX(self.p.x);
    const int by = grid.BucketY(self.p.y);
    const Beacon* best = nullptr;
    long long best_d2 = 0;
    for (int r = 0;; ++r) {
      // Ring r: buckets at Chebyshev bucket distance exactly r.
      for (int yy = by - r; yy <= by + r; ++yy) {
        if (yy < 0 || yy >= bh) continue;
        const bool edge_row = yy == by - r || yy == by + r;
        for (int xx = bx - r; xx <= bx + r; xx += edge_row ? 1 : std::max(1, 2 * r)) {
          if (xx < 0 || xx >= bw) continue;
          for (const Beacon& b : grid.BucketBeacons(xx, yy)) {
            if (b.id == self.id) continue;  // ids are distinct
            const long long d2 = DistanceSquared(self.p, b.p);
            if (best == nullptr || d2 < best_d2 || (d2 == best_d2 && b.id < best->id)) {
              best = &b;
              best_d2 = d2;
            }
          }
        }
      }
      // Every unvisited bucket is at least r * g + 1 away along one axis.
      const long long bound = static_cast<long long>(r) * g + 1;
      if (best != nullptr && best_d2 < bound * bound) break;
      if (r > bw + bh) break;  // the whole grid is visited
    }
    if (best != nullptr) out[i] = *best;
  }
}

}  // namespace firefleet::core
