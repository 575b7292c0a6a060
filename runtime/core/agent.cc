#include "runtime/core/agent.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "runtime/core/check.h"
#include "runtime/core/enum_names.h"

namespace firefleet::core {

namespace {

// Values closer than this are ties (cross products and distances are computed in double).
constexpr double kTieEps = 1e-12;

// Unit vectors of the nine moves (stay: zero), by move index.
constexpr double kInvSqrt2 = 0.70710678118654752440;
constexpr Vec2d kUnitMoves[kNumMoves] = {
    {-kInvSqrt2, kInvSqrt2}, {0.0, 1.0},  {kInvSqrt2, kInvSqrt2},
    {-1.0, 0.0},             {0.0, 0.0},  {1.0, 0.0},
    {-kInvSqrt2, -kInvSqrt2}, {0.0, -1.0}, {kInvSqrt2, -kInvSqrt2}};

Vec2d UnitMove(Move m) { return kUnitMoves[Index(m)]; }

}  // namespace

std::string_view MoveName(Move m) {
  static constexpr std::string_view kNames[kNumMoves] = {
      "up-left", "up", "up-right", "left", "stay", "right", "down-left", "down", "down-right"};
  return kNames[Index(m)];
}

Image TakeImage(const Forest& forest, Vec2i p, int h, int w) {
  Image image;
  TakeImageInto(forest, p, h, w, image);
  return image;
}

void TakeImageInto(const Forest& forest, Vec2i p, int h, int w, Image& image) {
  image.h = h;
  image.w = w;
  // Pixel (r, c) shows cell (row0 + r, col0 + c); inside the forest the rows are contiguous.
  const int row0 = forest.height() - p.y - h / 2;
  const int col0 = p.x - w / 2 - 1;
  if (row0 >= 0 && row0 + h <= forest.height() && col0 >= 0 && col0 + w <= forest.width()) {
    const Tree* cells = forest.cells().data();
    for (int r = 0; r < h; ++r) {
      std::copy_n(cells + static_cast<std::ptrdiff_t>(row0 + r) * forest.width() + col0, w,
                  image.pixels.data() + r * w);
    }
    return;
  }
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      const Vec2i q{p.x + c - w / 2, p.y + h / 2 - r};
      const Cell cell = AgentFrameToCell(forest.height(), q);
      image.pixels[r * w + c] = forest.At(cell.row, cell.col);
    }
  }
}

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

Vec2d RotationVector(Vec2i p, Vec2d q_fire) {
  const Vec2d u = Unit(p.x - q_fire.x, p.y - q_fire.y);
  return {u.y, -u.x};
}

bool MustYield(const Observation& obs) { return obs.nearest && obs.id > obs.nearest->id; }

void MakeFeatures(const Observation& obs, std::span<float> out) {
  const int n = obs.image.h * obs.image.w;
  FIREFLEET_THROW_UNLESS(static_cast<int>(out.size()) == FeatureSize(obs.image.h, obs.image.w),
                         "feature buffer has ", out.size(), " floats, expected ",
                         FeatureSize(obs.image.h, obs.image.w));
  for (int i = 0; i < n; ++i) out[i] = static_cast<float>(obs.image.pixels[i]);
  const Vec2d v = RotationVector(obs.p, obs.q_fire);
  out[n + 0] = static_cast<float>(v.x);
  out[n + 1] = static_cast<float>(v.y);
  out[n + 2] = MustYield(obs) ? 1.0f : 0.0f;
  Vec2d w{0.0, 0.0};
  if (obs.nearest) w = Unit(obs.p.x - obs.nearest->p.x, obs.p.y - obs.nearest->p.y);
  out[n + 3] = static_cast<float>(w.x);
  out[n + 4] = static_cast<float>(w.y);
}

Move ApproachMove(Vec2i p, Vec2d q_fire) {
  static constexpr Move kOrder[8] = {Move::kUp,       Move::kRight,   Move::kDown,
                                     Move::kLeft,     Move::kUpLeft,  Move::kUpRight,
                                     Move::kDownRight, Move::kDownLeft};
  Move best = kOrder[0];
  double best_d = 0.0;
  for (int k = 0; k < 8; ++k) {
    const Vec2i d = Delta(kOrder[k]);
    const double dist = std::abs(p.x + d.x - q_fire.x) + std::abs(p.y + d.y - q_fire.y);
    if (k == 0 || dist < best_d - kTieEps) {
      best = kOrder[k];
      best_d = dist;
    }
  }
  return best;
}

Move ClockwiseProposal(Vec2i p, Vec2d q_fire) {
  static constexpr Move kOrder[8] = {Move::kUpLeft,   Move::kUp,   Move::kUpRight,
                                     Move::kLeft,     Move::kRight, Move::kDownLeft,
                                     Move::kDown,     Move::kDownRight};
  const Vec2d r = Unit(p.x - q_fire.x, p.y - q_fire.y);
  Move best = kOrder[0];
  double best_v = 0.0;
  for (int k = 0; k < 8; ++k) {
    const double v = Cross(r, UnitMove(kOrder[k]));
    if (k == 0 || v < best_v - kTieEps) {
      best = kOrder[k];
      best_v = v;
    }
  }
  return best;
}

std::array<Move, 2> LeftMoves(Move proposal) {
  switch (proposal) {
    case Move::kUpLeft: return {Move::kDownLeft, Move::kLeft};
    case Move::kUp: return {Move::kLeft, Move::kUpLeft};
    case Move::kUpRight: return {Move::kUpLeft, Move::kUp};
    case Move::kRight: return {Move::kUp, Move::kUpRight};
    case Move::kDownRight: return {Move::kUpRight, Move::kRight};
    case Move::kDown: return {Move::kRight, Move::kDownRight};
    case Move::kDownLeft: return {Move::kDownRight, Move::kDown};
    case Move::kLeft: return {Move::kDown, Move::kDownLeft};
    case Move::kStay: break;
  }
  return {Move::kStay, Move::kStay};
}

Move RightMove(Move proposal) {
  switch (proposal) {
    case Move::kUpLeft: return Move::kUp;
    case Move::kUp: return Move::kUpRight;
    case Move::kUpRight: return Move::kRight;
    case Move::kRight: return Move::kDownRight;
    case Move::kDownRight: return Move::kDown;
    case Move::kDown: return Move::kDownLeft;
    case Move::kDownLeft: return Move::kLeft;
    case Move::kLeft: return Move::kUpLeft;
    case Move::kStay: break;
  }
  return Move::kStay;
}

Move HeuristicMove(const Observation& obs) {
  return HeuristicMove(obs, ClockwiseProposal(obs.p, obs.q_fire));
}

Move ProposalCache::Get(Vec2i p, Vec2d q_fire) {
  if (!has_q_ || !(q_fire == q_fire_)) {
    has_q_ = true;
    q_fire_ = q_fire;
    if (++generation_ == 0) {  // the stamps wrapped: forget them for real
      entries_.fill(Entry{});
      generation_ = 1;
    }
  }
  Entry& e = entries_[static_cast<std::size_t>((p.x & (kSide - 1)) * kSide + (p.y & (kSide - 1)))];
  if (e.generation != generation_ || !(e.p == p)) e = {p, generation_, ClockwiseProposal(p, q_fire)};
  return e.move;
}

Move HeuristicMove(const Observation& obs, Move proposal) {
  const Image& img = obs.image;
  Move chosen = proposal;

  // Step 3: a burning tree to the left, else a burnt one.
  const std::array<Move, 2> left = LeftMoves(proposal);
  auto state_of = [&img](Move m) {
    const Vec2i d = Delta(m);
    return img.AtOffset(d.x, d.y);
  };
  bool turned_left = false;
  for (const Tree wanted : {Tree::kOnFire, Tree::kBurnt}) {
    for (const Move m : left) {
      if (state_of(m) == wanted) {
        chosen = m;
        turned_left = true;
        break;
      }
    }
    if (turned_left) break;
  }

  // Step 4: heading into healthy forest far from the fire line: turn right.
  if (!turned_left && state_of(proposal) == Tree::kHealthy) {
    const Vec2i d = Delta(proposal);
    int healthy = 0;
    for (int a = -1; a <= 1; ++a) {
      for (int b = -1; b <= 1; ++b) {
        if (a == 0 && b == 0) continue;
        healthy += img.AtOffset(d.x + a, d.y + b) == Tree::kHealthy;
      }
    }
    if (healthy >= 6) chosen = RightMove(proposal);
  }

  // Step 5: yield to the nearest agent.
  if (MustYield(obs) && DistanceSquared(obs.p + Delta(chosen), obs.nearest->p) <= 1) {
    chosen = Move::kStay;
  }
  return chosen;
}

double Reward(const Observation& obs, Move move, const Forest& forest) {
  const Vec2i d = Delta(move);
  const Vec2i target = obs.p + d;
  const Tree target_state = obs.image.AtOffset(d.x, d.y);
  const Cell cell = AgentFrameToCell(forest.height(), target);
  double reward = 0.0;

  if (target_state == Tree::kOnFire) {
    const bool boundary = forest.At(cell.row - 1, cell.col) == Tree::kHealthy ||
                          forest.At(cell.row + 1, cell.col) == Tree::kHealthy ||
                          forest.At(cell.row, cell.col - 1) == Tree::kHealthy ||
                          forest.At(cell.row, cell.col + 1) == Tree::kHealthy;
    reward += boundary ? 1.0 : -2.0;
  } else if (target_state == Tree::kHealthy) {
    bool near_fire = false;
    for (int a = -1; a <= 1 && !near_fire; ++a) {
      for (int b = -1; b <= 1; ++b) {
        if (a == 0 && b == 0) continue;
        const int r = cell.row + a;
        const int c = cell.col + b;
        if (forest.Inside(r, c) && forest.At(r, c) != Tree::kHealthy) {
          near_fire = true;
          break;
        }
      }
    }
    reward += near_fire ? 0.5 : -1.0;
  }

  if (MustYield(obs)) {
    const Vec2i pj = obs.nearest->p;
    if (DistanceSquared(target, pj) <= 1) {
      reward -= 10.0;
    } else if (DistanceSquared(obs.p, pj) <= 1) {
      reward += 1.0;
    }
  }

  const Vec2d r = Unit(obs.p.x - obs.q_fire.x, obs.p.y - obs.q_fire.y);
  if (-Cross(r, UnitMove(move)) >= 0.0) reward += 1.0;
  return reward;
}

namespace {
constexpr EnumName<RefillMode> kRefillModes[] = {
    {RefillMode::kStation, "station"}, {RefillMode::kNever, "never"}, {RefillMode::kLegacy, "legacy"}};
constexpr EnumName<Bounds> kBoundsNames[] = {
    {Bounds::kNone, "none"}, {Bounds::kRim, "rim"}, {Bounds::kForest, "forest"}};
}  // namespace

const char* RefillModeName(RefillMode mode) { return NameOf<RefillMode>(kRefillModes, mode); }

RefillMode ParseRefillMode(const std::string& name) {
  return ParseName<RefillMode>(kRefillModes, name, "refill mode");
}

const char* BoundsName(Bounds bounds) { return NameOf<Bounds>(kBoundsNames, bounds); }

Bounds ParseBounds(const std::string& name) {
  return ParseName<Bounds>(kBoundsNames, name, "--bounds");
}

Frame AllowedFrame(Bounds bounds, int height, int width) {
  switch (bounds) {
    case Bounds::kNone: break;
    case Bounds::kRim: return {true, {0, 0}, {width + 1, height + 1}};
    case Bounds::kForest: return {true, {1, 1}, {width, height}};
  }
  return {};
}

std::uint16_t AllowedMoves(const Frame& frame, Vec2i p) {
  if (!frame.bounded) return kAllMovesMask;
  std::uint16_t allowed = 0;
  for (int m = 0; m < kNumMoves; ++m) {
    if (frame.Contains(p + Delta(static_cast<Move>(m)))) allowed |= 1u << m;
  }
  return allowed;
}

Move BoundedMove(const Frame& frame, Vec2i p, Move m) {
  const Vec2i t = p + Delta(m);
  if (frame.Contains(t)) return m;
  const Vec2i d = frame.Clamp(t) - p;
  return MoveFromDelta(std::clamp(d.x, -1, 1), std::clamp(d.y, -1, 1));
}

AgentBrain::AgentBrain(int id, int capacity, RefillMode mode, int u_limit, Frame frame)
    : id_(id), capacity_(capacity), mode_(mode), u_limit_(u_limit), frame_(frame), tank_(capacity) {
  FIREFLEET_THROW_UNLESS(capacity >= 0, "capacity must be >= 0 (0 = unlimited), got ", capacity);
  FIREFLEET_THROW_UNLESS(u_limit >= 1, "u_limit must be >= 1, got ", u_limit);
}

Observation AgentBrain::Sense(Observation obs, std::span<const Beacon> heard) {
  SenseInPlace(obs, heard);
  return obs;
}

Observation AgentBrain::Sense(Observation obs) {
  SenseInPlace(obs);
  return obs;
}

void AgentBrain::SenseInPlace(Observation& obs, std::span<const Beacon> heard) {
  SenseInPlace(obs);
  if (obs.tau < 0) return;
  if (obs.tau % u_limit_ == 0) {
    // A model update came after the previous step (or the episode starts): no tree is treated.
    treated_.Clear();
  } else {
    // The positions after the previous step, which was in this interval: whoever stands on a
    // burning tree dumped on it then. Only cells this agent can still reach in the interval.
    const auto remember = [&](Vec2i c) {
      if (std::max(std::abs(c.x - obs.p.x), std::abs(c.y - obs.p.y)) > u_limit_ + 1) return;
      treated_.Insert(c);
    };
    remember(obs.p);
    for (const Beacon& b : heard) {
      if (b.id != id_) remember(b.p);
    }
  }
  obs.treated = 0;
  for (int m = 0; m < kNumMoves; ++m) {
    if (treated_.Contains(obs.p + Delta(static_cast<Move>(m)))) {
      obs.treated |= static_cast<std::uint16_t>(1u << m);
    }
  }
}

void AgentBrain::SenseInPlace(Observation& obs) {
  if (!parked_ && !needs_refill_ && obs.image.Centre() != Tree::kHealthy) memory_ = true;
  obs.memory = memory_;
  obs.tank = unlimited() ? -1 : tank_;
  obs.capacity = capacity_;
  obs.allowed = AllowedMoves(frame_, obs.p);
}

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

Decision AgentBrain::Commit(const Observation& obs, Move move) {
  if (parked_ || needs_refill_) return {};  // hover / stay parked
  Decision dec;
  dec.move = BoundedMove(frame_, obs.p, move);
  const Vec2i d = Delta(dec.move);
  if (obs.image.AtOffset(d.x, d.y) == Tree::kOnFire) {
    dec.drop = true;
    if (capacity_ == 0) return dec;
    if (legacy_empty_) {
      // The reference code's behaviour: a dump from an "empty" tank drives it negative, and a
      // negative tank never reads empty again.
      legacy_empty_ = false;
      tank_ = -1;
      return dec;
    }
    --tank_;
    if (tank_ == 0) {
      dec.to_station = true;
      memory_ = false;
      switch (mode_) {
        case RefillMode::kStation: needs_refill_ = true; break;
        case RefillMode::kNever: parked_ = true; break;
        case RefillMode::kLegacy: legacy_empty_ = true; break;
      }
    }
  } else if (legacy_empty_) {
    dec.to_station = true;  // put back at the station
    memory_ = false;
  }
  return dec;
}

void AgentBrain::Refill() {
  tank_ = capacity_;
  needs_refill_ = false;
  memory_ = false;
}

}  // namespace firefleet::core
