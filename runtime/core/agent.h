// What one UAV senses and how it decides (SPEC §2-3): camera image, fire alert, nearest-agent
// beacon, memory, the 14-float feature vector, the approach rule, the paper's heuristic and the
// training reward. Everything here works from the agent's own observation only; the world side
// (true poses, forest) lives in world.h.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "runtime/core/forest.h"
#include "runtime/core/geometry.h"

namespace firefleet::core {

// Largest supported camera (odd sides up to 9).
inline constexpr int kMaxCameraSide = 9;

// An h x w camera image, row-major with the top row at the highest y; the agent is at the centre.
struct Image {
  int h = 3;
  int w = 3;
  std::array<Tree, kMaxCameraSide * kMaxCameraSide> pixels{};

  Tree At(int r, int c) const { return pixels[r * w + c]; }
  // Pixel at offset (dx, dy) from the agent in the agent frame; outside the image reads Healthy.
  Tree AtOffset(int dx, int dy) const {
    const int r = h / 2 - dy;
    const int c = w / 2 + dx;
    if (r < 0 || r >= h || c < 0 || c >= w) return Tree::kHealthy;
    return At(r, c);
  }
  Tree Centre() const { return AtOffset(0, 0); }
};

// The camera image an agent at `p` (agent frame) takes of `forest`; off-forest cells read Healthy.
Image TakeImage(const Forest& forest, Vec2i p, int h, int w);
// The same into `out` (sets h, w and the first h * w pixels; the others are left alone).
void TakeImageInto(const Forest& forest, Vec2i p, int h, int w, Image& out);

// Another agent heard on the radio.
struct Beacon {
  int id = 0;
  Vec2i p;
};

// Observation::allowed with every move allowed.
inline constexpr std::uint16_t kAllMovesMask = (1u << kNumMoves) - 1;

// Where agents may go (world option --bounds; docs/design.md), in the agent frame of SPEC §2:
//   kNone   anywhere (SPEC §2: agents may leave the forest);
//   kRim    x in [0, W + 1], y in [0, H + 1]: the forest and its one-cell rim (the frame the
//           Robotarium lattice shows);
//   kForest x in [1, W], y in [1, H]: the forest cells.
enum class Bounds { kNone, kRim, kForest };
const char* BoundsName(Bounds bounds);
// Parses "none", "rim" or "forest"; throws firefleet::Error otherwise.
Bounds ParseBounds(const std::string& name);
// The allowed frame of `bounds` for a height x width forest (unbounded for kNone).
Frame AllowedFrame(Bounds bounds, int height, int width);
// Bit m set when p + Delta(m) lies in `frame` (kAllMovesMask when unbounded).
std::uint16_t AllowedMoves(const Frame& frame, Vec2i p);
// The move an agent at `p` makes instead of `m` to stay in `frame`: the target t = p + m is
// clamped into the frame (t'), and the move is t' - p with each component clamped to [-1, 1].
// `m` itself when its target is inside; from outside the frame, one step towards it.
Move BoundedMove(const Frame& frame, Vec2i p, Move m);

// Everything one agent knows when it decides at step tau.
struct Observation {
  int id = 0;
  Vec2i p;                        // own position, agent frame
  Image image;                    // taken at p before moving
  Vec2d q_fire;                   // fire alert: mean initial fire position
  std::optional<Beacon> nearest;  // nearest other agent, if any is heard
  bool memory = false;            // c, already updated from this image
  // Own tank (onboard state, filled by AgentBrain::Sense): units left, -1 = unlimited; capacity
  // d, 0 = unlimited. Read by the MADQN tank-economy action rule and the extended-tank layout.
  int tank = -1;
  int capacity = 0;
  // The agent step this observation belongs to (the camera's tau; -1 = unknown). With it the
  // AgentBrain knows where the current model-update interval began (SPEC §2: an update after
  // every u_limit steps, the first after the first u_limit steps).
  std::int64_t tau = -1;
  // Filled by AgentBrain::Sense(obs, heard): bit m set when the target cell of move m (index of
  // geometry.h's order) is a cell this agent or an agent it heard stood on after a step of the
  // current model-update interval. An agent that stands on a burning tree has dumped on it, so a
  // burning target with its bit set is already treated until the next update. Read by the MADQN
  // beacon-economy action rule; the features never use it.
  std::uint16_t treated = 0;
  // Filled by AgentBrain::Sense: bit m set when the target p + Delta(m) of move m (index of
  // geometry.h's order) lies in the allowed frame the brain was built with (--bounds); all nine
  // bits when the world is unbounded. Read by the MADQN policy (disallowed moves get Q = -inf).
  std::uint16_t allowed = kAllMovesMask;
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

// Feature vector length for an h x w camera: h*w image codes, v (2), e (1), w (2).
constexpr int FeatureSize(int h, int w) { return h * w + 5; }
inline constexpr int kFeatureSize3x3 = FeatureSize(3, 3);

// Writes the feature vector s of SPEC §2 into `out` (FeatureSize(h, w) floats).
void MakeFeatures(const Observation& obs, std::span<float> out);

// v: the unit vector of p - q_fire rotated by -90 degrees, (dy, -dx).
Vec2d RotationVector(Vec2i p, Vec2d q_fire);
// e: 1 when this agent must yield to its nearest agent (its id is greater).
bool MustYield(const Observation& obs);

// Approach rule (c = false): the non-stay move whose target is nearest q_fire in L1 distance,
// ties broken up, right, down, left, up-left, up-right, down-right, down-left.
Move ApproachMove(Vec2i p, Vec2d q_fire);

// The paper's hand-tuned heuristic for c = true (SPEC §3 steps 1-5).
Move HeuristicMove(const Observation& obs);
// The same, given step 2's proposal ClockwiseProposal(obs.p, obs.q_fire).
Move HeuristicMove(const Observation& obs, Move proposal);

// ClockwiseProposal memoised by position for the current fire alert (a team plays over the same
// few hundred cells, and the alert changes only with the episode's fire): the same answers.
class ProposalCache {
 public:
  Move Get(Vec2i p, Vec2d q_fire);

 private:
  static constexpr int kSide = 64;  // direct-mapped by (x mod 64, y mod 64)
  struct Entry {
    Vec2i p;
    std::uint32_t generation = 0;  // valid when equal to the cache's generation
    Move move = Move::kStay;
  };
  std::array<Entry, kSide * kSide> entries_{};
  Vec2d q_fire_;
  bool has_q_ = false;
  std::uint32_t generation_ = 0;
};

// The heuristic's parts, exposed for tests.
Move ClockwiseProposal(Vec2i p, Vec2d q_fire);
std::array<Move, 2> LeftMoves(Move proposal);
Move RightMove(Move proposal);

// Training reward of SPEC §3 for an agent with c = true that takes `move` from `obs.p`. The
// target's own state is read from the image; its neighbours from `forest` at the same moment.
double Reward(const Observation& obs, Move move, const Forest& forest);

// Refill behaviour when a limited tank runs empty (SPEC §2).
enum class RefillMode { kStation, kNever, kLegacy };
const char* RefillModeName(RefillMode mode);
// Parses "station", "never" or "legacy"; throws firefleet::Error otherwise.
RefillMode ParseRefillMode(const std::string& name);

// What an agent sends to the world for one step.
struct Decision {
  Move move = Move::kStay;
  bool drop = false;        // dump retardant on the target cell (it is burning)
  bool to_station = false;  // after moving (and dropping), fly to the base station
};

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

// The model-update interval an agent assumes when it is not told (SPEC §2's default u_limit).
inline constexpr int kDefaultULimit = 6;

// An agent's onboard state: memory c, its retardant tank and the cells it knows to be treated in
// the current model-update interval. The same class runs in the in-process simulator and in the
// uav_agent process.
class AgentBrain {
 public:
  // capacity 0 = unlimited; u_limit = agent steps per model update (the world's, SPEC §2);
  // frame = where the agent may go (AllowedFrame of the world's --bounds; default unbounded).
  AgentBrain(int id, int capacity, RefillMode mode, int u_limit = kDefaultULimit, Frame frame = {});

  int id() const { return id_; }
  bool memory() const { return memory_; }
  int tank() const { return tank_; }
  bool unlimited() const { return capacity_ == 0 || tank_ < 0; }
  bool parked() const { return parked_; }
  // True when the agent waits at the station for a refill (station mode, tank empty).
  bool needs_refill() const { return needs_refill_; }

  const Frame& frame() const { return frame_; }

  // Updates memory c from the image of `obs` (the image taken before moving) and returns obs
  // with its `memory`, tank and `allowed` fields set.
  Observation Sense(Observation obs);
  // Sense() plus the interval memory: when obs.tau >= 0, forgets the remembered cells at the
  // start of a model-update interval (tau % u_limit == 0), else remembers obs.p and every heard
  // beacon position within u_limit + 1 cells (Chebyshev) of obs.p (the positions after the
  // previous step, which belongs to the same interval). Then sets obs.treated from the memory.
  // `heard` may contain this agent's own id (skipped; obs.p is used) and beacons out of reach
  // (ignored), in any order. O(1) per heard beacon; allocates only while the memory grows past
  // its largest size so far.
  Observation Sense(Observation obs, std::span<const Beacon> heard);
  // The same two, on `obs` in place (what the in-process simulation calls: no copies).
  void SenseInPlace(Observation& obs);
  void SenseInPlace(Observation& obs, std::span<const Beacon> heard);
  // Cells remembered as treated in the current interval (agent frame), for tests.
  std::span<const Vec2i> treated_cells() const { return treated_.cells(); }

  // Turns the policy's move into the step's decision: first the move is kept in the frame
  // (BoundedMove; the decision's move is the one executed), then retardant, tank accounting and
  // refill. `obs` is the one returned by Sense() this step.
  Decision Commit(const Observation& obs, Move move);

  // Station mode: the base station granted a refill; the tank is full again.
  void Refill();

 private:
  int id_;
  int capacity_;
  RefillMode mode_;
  int u_limit_;
  Frame frame_;
  CellSet treated_;  // cells stood on since the interval began
  int tank_;
  bool memory_ = false;
  bool parked_ = false;        // never mode: empty for good
  bool legacy_empty_ = false;  // legacy mode: tank hit 0, waiting at the station
  bool needs_refill_ = false;
};

}  // namespace firefleet::core
