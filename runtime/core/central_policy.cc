#include "runtime/core/central_policy.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <tuple>

#include "runtime/core/check.h"
#include "runtime/core/world.h"

namespace firefleet::core {

namespace {

int Chebyshev(Vec2i a, Vec2i b) { return std::max(std::abs(a.x - b.x), std::abs(a.y - b.y)); }

// The lattice offset of each Side from a cell: above, below, left, right.
constexpr int kSideDr[4] = {-1, 1, 0, 0};
constexpr int kSideDc[4] = {0, 0, -1, 1};
// The side of a neighbour at offset k as seen from that neighbour: the cell below sees its
// upper neighbour on kAbove, and so on.
constexpr Side kOpposite[4] = {Side::kBelow, Side::kAbove, Side::kRight, Side::kLeft};

// Steps beyond this score as this many (the discount has long made them negligible).
constexpr int kMaxSteps = 511;

}  // namespace

CentralPolicy::CentralPolicy(CentralOptions options) : options_(options) {
  FIREFLEET_THROW_UNLESS(options_.discount > 0.0 && options_.discount <= 1.0,
                         "central policy: discount must be in (0, 1], got ", options_.discount);
  FIREFLEET_THROW_UNLESS(options_.targets_per_agent >= 1,
                         "central policy: targets_per_agent must be >= 1, got ",
                         options_.targets_per_agent);
  discount_pow_.resize(kMaxSteps + 1);
  for (int s = 0; s <= kMaxSteps; ++s) discount_pow_[s] = std::pow(options_.discount, s);
}

void CentralPolicy::FindTargets(const World& world) {
  const Forest& forest = world.forest();
  const int w = forest.width();
  if (target_at_.size() != static_cast<size_t>(forest.size())) {
    target_at_.assign(forest.size(), -1);
  } else {
    for (const Target& t : targets_) target_at_[t.cell] = -1;  // forget the previous step's
  }
  targets_.clear();
  for (const int i : forest.burning()) {
    const int r = i / w;
    const int c = i % w;
    // For each healthy neighbour n: how much less likely n ignites in the next update without
    // this tree, p(this -> n) * prod over n's other burning neighbours of (1 - p(them -> n)),
    // weighted by 1 + onward * (n's healthy neighbours), the trees n would threaten in turn.
    double value = 0.0;
    for (int k = 0; k < 4; ++k) {
      const int nr = r + kSideDr[k];
      const int nc = c + kSideDc[k];
      if (!forest.Inside(nr, nc) || forest.At(nr, nc) != Tree::kHealthy) continue;
      double others = 1.0;
      int healthy = 0;
      for (int j = 0; j < 4; ++j) {
        const int mr = nr + kSideDr[j];
        const int mc = nc + kSideDc[j];
        if (!forest.Inside(mr, mc) || (mr == r && mc == c)) continue;
        const Tree t = forest.At(mr, mc);
        healthy += t == Tree::kHealthy;
        if (t == Tree::kOnFire) others *= 1.0 - forest.SpreadProbability(nr, nc, static_cast<Side>(j));
      }
      value += forest.SpreadProbability(nr, nc, kOpposite[k]) * others *
               (1.0 + options_.onward * healthy);
    }
    if (value > 0.0) {
      target_at_[i] = static_cast<int>(targets_.size());
      targets_.push_back({CellToAgentFrame(forest.height(), {r, c}), i, value,
                          forest.HasRetardant(r, c)});
    }
  }
}

Move CentralPolicy::MoveTowards(const World& world, Vec2i p, std::uint16_t allowed, int t,
                                bool limited) {
  if (t < 0) return Move::kStay;
  const Forest& forest = world.forest();
  const Vec2i goal = targets_[t].p;
  // Lexicographic: a limited tank first avoids dumping for nothing (on a treated tree, one with
  // no healthy neighbour or one another agent lands on now, its goal included); then Chebyshev
  // steps left, then what landing there does (a drop on an untreated front tree on the way is
  // welcome), then Euclidean distance.
  using Key = std::tuple<bool, int, int, long long>;
  Move best = Move::kStay;
  Key best_key{true, 0, 0, 0};
  bool found = false;
  for (int m = 0; m < kNumMoves; ++m) {
    if ((allowed & (1u << m)) == 0) continue;
    const Vec2i q = p + Delta(static_cast<Move>(m));
    const Cell cell = AgentFrameToCell(forest.height(), q);
    bool wasted = false;
    int penalty = 0;
    if (forest.At(cell.row, cell.col) == Tree::kOnFire) {
      wasted = forest.HasRetardant(cell.row, cell.col) ||
               target_at_[cell.row * forest.width() + cell.col] < 0 ||
               std::find(claimed_.begin(), claimed_.end(), q) != claimed_.end();
      if (q != goal) penalty = wasted ? 1 : -1;
    }
    const Key key{limited && wasted, Chebyshev(q, goal), penalty, DistanceSquared(q, goal)};
    if (!found || key < best_key) {
      found = true;
      best = static_cast<Move>(m);
      best_key = key;
    }
  }
  return best;
}

void CentralPolicy::Act(std::span<const Observation> obs, std::span<Move> out) {
  FIREFLEET_THROW_UNLESS(world_ != nullptr,
                         "policy central reads the true world and runs in-process only (sim, "
                         "eval, table2), not in agent processes or with tracked robots");
  const World& world = *world_;
  world_ = nullptr;  // handed in again before the next step
  FindTargets(world);

  const int n = static_cast<int>(obs.size());
  const int u = world.config().u_limit;
  // Agent steps left in this model-update interval, this one included: a tree landed on within
  // them is treated before the next update; marks are cleared by the update.
  const auto in_interval = static_cast<int>(u - world.tau() % u);

  pairs_.clear();
  for (int a = 0; a < n; ++a) {
    best_.clear();
    for (int t = 0; t < static_cast<int>(targets_.size()); ++t) {
      const Target& target = targets_[t];
      // The step on which a drop there happens (staying on it drops again on this step).
      const int steps = std::max(1, Chebyshev(obs[a].p, target.p));
      if (target.treated && steps <= in_interval) continue;  // it would treat it for nothing
      best_.push_back({target.value * discount_pow_[std::min(steps, kMaxSteps)], a, t});
    }
    const auto keep = std::min<size_t>(best_.size(), options_.targets_per_agent);
    auto by_score = [](const Pair& x, const Pair& y) {
      if (x.score != y.score) return x.score > y.score;
      return x.target < y.target;
    };
    std::partial_sort(best_.begin(), best_.begin() + keep, best_.end(), by_score);
    pairs_.insert(pairs_.end(), best_.begin(), best_.begin() + keep);
  }
  std::sort(pairs_.begin(), pairs_.end(), [](const Pair& x, const Pair& y) {
    if (x.score != y.score) return x.score > y.score;
    if (x.agent != y.agent) return x.agent < y.agent;
    return x.target < y.target;
  });

  // Greedy assignment: best pair first, one agent per target; agents left over (more agents
  // than targets) follow their best target anyway, to be near when the front moves.
  assigned_.assign(n, -1);
  target_taken_.assign(targets_.size(), 0);
  for (const Pair& pr : pairs_) {
    if (assigned_[pr.agent] >= 0 || target_taken_[pr.target]) continue;
    assigned_[pr.agent] = pr.target;
    target_taken_[pr.target] = 1;
  }
  for (const Pair& pr : pairs_) {
    if (assigned_[pr.agent] < 0) assigned_[pr.agent] = pr.target;
  }

  claimed_.clear();
  const Forest& forest = world.forest();
  for (int a = 0; a < n; ++a) {
    const Observation& o = obs[a];
    const bool limited = o.capacity > 0 && o.tank >= 0;
    out[a] = MoveTowards(world, o.p, o.allowed, assigned_[a], limited);
    const Vec2i q = o.p + Delta(out[a]);
    const Cell cell = AgentFrameToCell(forest.height(), q);
    if (forest.At(cell.row, cell.col) == Tree::kOnFire) claimed_.push_back(q);
  }
}

}  // namespace firefleet::core
