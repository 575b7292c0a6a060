#include "runtime/core/robots/fleet.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <optional>
#include <vector>

namespace firefleet::core::robots {
namespace {

// Slot sets in cell axes, in units of Arena::SlotOffset() (the slot box is [-1, 1]^2).
// Two robots: opposite corners (2 sqrt(2) apart). Three: the largest equilateral triangle in
// the square (side 2 / cos 15 deg = 2.07, vs 2 for three corners), one vertex at a corner. Four:
// the corners (2 apart). With the robots parked at a common heading (vehicle.h) the controlled
// points are as far apart as the centres.
constexpr double kTan15 = 0.26794919243112270;
struct SlotSet {
  int count;
  std::array<Vec2d, 4> slots;
};
constexpr SlotSet Triangle(double sx, double sy) {
  return {3, {{{sx, sy}, {-sx, sy * (1 - 2 * kTan15)}, {sx * (1 - 2 * kTan15), -sy}, {}}}};
}
constexpr std::array<SlotSet, 2> kPairs = {
    {{2, {{{1, 1}, {-1, -1}, {}, {}}}}, {2, {{{-1, 1}, {1, -1}, {}, {}}}}}};
constexpr std::array<SlotSet, 4> kTriples = {
    {Triangle(-1, -1), Triangle(1, -1), Triangle(1, 1), Triangle(-1, 1)}};
constexpr std::array<SlotSet, 1> kQuads = {{{4, {{{1, 1}, {-1, 1}, {-1, -1}, {1, -1}}}}}};

// The slot at `unit` (slot-box units) of the cell centred at `centre` (metres).
Vec2d Slot(const Arena& arena, Vec2d centre, Vec2d unit) {
  const double a = arena.SlotOffset();
  const double c = std::cos(arena.rotation_rad);
  const double s = std::sin(arena.rotation_rad);
  const double x = a * unit.x;
  const double y = a * unit.y;
  return arena.ClampInside({centre.x + c * x - s * y, centre.y + s * x + c * y});
}

struct Goal {
  int id;
  Vec2i cell;
  Vec2d p;     // metres, arena frame
  Vec2d from;  // metres: where it stood when its move was commanded
  bool has_from;
};

// Clearance of a slot set from the goal cells around `cell`: the smallest distance of one of
// its slots to the centre of a neighbouring cell that some robot was commanded to.
double NeighbourClearance(const Arena& arena, int forest_side, Vec2i cell, const SlotSet& set,
                          std::span<const Goal> goals) {
  const Vec2d centre = arena.CellCentre(forest_side, cell);
  double score = 1e9;
  for (int i = 0; i < set.count; ++i) {
    const Vec2d q = Slot(arena, centre, set.slots[i]);
    for (const Goal& g : goals) {
      if (g.cell == cell || std::abs(g.cell.x - cell.x) > 1 || std::abs(g.cell.y - cell.y) > 1) {
        continue;
      }
      const Vec2d c = arena.CellCentre(forest_side, g.cell);
      score = std::min(score, std::hypot(q.x - c.x, q.y - c.y));
    }
  }
  return score;
}

// The first guess of the goals of the robots commanded into `cell` (indices `members` of
// `goals`, in id order): the centre for one robot; else a slot set (two: the diagonal farther
// from the neighbouring cells' goals; three: the triangle, four: the corners, each with the
// assignment below) whose slots go to the robots so that the summed distance from where they
// stood when their moves were commanded is least (a least-length matching never crosses: nobody
// drives through the others' slots). Ties, and robots whose start cell is unknown, go in id order.
void InitialSlots(const Arena& arena, int forest_side, Vec2i cell, std::span<const int> members,
                  std::span<Goal> goals) {
  const Vec2d centre = arena.CellCentre(forest_side, cell);
  const int n = static_cast<int>(members.size());
  if (n == 1) {
    goals[members[0]].p = arena.ClampInside(centre);
    return;
  }
  std::span<const SlotSet> sets = kQuads;
  if (n == 2) sets = kPairs;
  if (n == 3) sets = kTriples;
  bool directed = n <= 4;
  for (const int m : members) directed = directed && goals[m].has_from;
  std::array<int, 4> order = {0, 1, 2, 3};
  const SlotSet* best = &sets[0];
  std::array<int, 4> best_order = order;
  double best_cost = 1e18;
  double best_clearance = -1.0;
  for (const SlotSet& set : sets) {
    const double clearance = NeighbourClearance(arena, forest_side, cell, set, goals);
    if (!directed) {  // id order; the set farthest from the neighbours
      if (clearance > best_clearance) {
        best_clearance = clearance;
        best = &set;
      }
      continue;
    }
    order = {0, 1, 2, 3};
    do {  // every assignment of the set's slots to the cell's robots (at most 4! = 24)
      double cost = 0.0;
      for (int i = 0; i < n; ++i) {
        const Vec2d q = Slot(arena, centre, set.slots[order[i]]);
        const Goal& g = goals[members[i]];
        cost += std::hypot(q.x - g.from.x, q.y - g.from.y);
      }
      // Two robots: the diagonal first by the neighbours (it decides the relaxation), then
      // the least travel; three and four: the least travel, then the neighbours.
      const bool better = n == 2
                              ? clearance > best_clearance + 1e-9 ||
                                    (clearance > best_clearance - 1e-9 && cost < best_cost - 1e-9)
                              : cost < best_cost - 1e-9 ||
                                    (cost < best_cost + 1e-9 && clearance > best_clearance + 1e-9);
      if (better) {
        best_cost = cost;
        best_clearance = clearance;
        best = &set;
        best_order = order;
      }
    } while (std::next_permutation(order.begin(), order.begin() + n));
  }
  // More than four robots in one cell: they double up on corners (they cannot all park).
  for (int i = 0; i < n; ++i) {
    const int slot = directed ? best_order[i] : i % best->count;
    goals[members[i]].p = Slot(arena, centre, best->slots[slot]);
  }
}

// Keeps p inside the slot box of `cell` (the arrival square shrunk by kSlotSlackM) and away
// from the walls.
Vec2d ClampToSlotBox(const Arena& arena, int forest_side, Vec2i cell, Vec2d p) {
  const Vec2d centre = arena.CellCentre(forest_side, cell);
  const double c = std::cos(arena.rotation_rad);
  const double s = std::sin(arena.rotation_rad);
  const double h = arena.SlotOffset();
  const double dx = p.x - centre.x;
  const double dy = p.y - centre.y;
  const double u = std::clamp(c * dx + s * dy, -h, h);  // cell axes
  const double v = std::clamp(-s * dx + c * dy, -h, h);
  return arena.ClampInside({centre.x + c * u - s * v, centre.y + s * u + c * v});
}

}  // namespace

Vec2d SlotGoal(const Arena& arena, int forest_side, int self_id, Vec2i cell,
               std::span<const PeerPose> peers, std::optional<Vec2d> self_from) {
  // Everyone's goal cell, in id order (the same list on every robot, whatever order it heard).
  std::vector<Goal> goals;
  goals.reserve(peers.size() + 1);
  const auto from_of = [&](const PeerPose& p) { return p.has_from ? p.from : Vec2d{}; };
  const PeerPose* me = nullptr;
  for (const PeerPose& p : peers) {
    if (p.id == self_id) me = &p;
  }
  if (self_from) {
    goals.push_back({self_id, cell, {}, *self_from, true});
  } else {
    goals.push_back({self_id, cell, {}, me ? from_of(*me) : Vec2d{}, me && me->has_from});
  }
  for (const PeerPose& p : peers) {
    if (p.id != self_id && p.has_goal) {
      goals.push_back({p.id, p.goal_cell, {}, from_of(p), p.has_from});
    }
  }
  std::sort(goals.begin(), goals.end(), [](const Goal& a, const Goal& b) { return a.id < b.id; });
  std::vector<int> members;
  members.reserve(goals.size());
  std::vector<bool> done(goals.size(), false);
  for (size_t i = 0; i < goals.size(); ++i) {
    if (done[i]) continue;
    members.clear();
    for (size_t j = i; j < goals.size(); ++j) {
      if (goals[j].cell == goals[i].cell) {
        members.push_back(static_cast<int>(j));
        done[j] = true;
      }
    }
    InitialSlots(arena, forest_side, goals[i].cell, members, goals);
  }
  // Relaxation: goals closer than kGoalSpacing push each other apart (half each, Jacobi
  // updates, so the result does not depend on the order), each staying in its slot box. Parked
  // at least this far apart, two robots keep the safety distance whatever their headings, so
  // the barrier never stops a robot short of its goal.
  const double spacing =
      arena.safety.safety_distance_m + 2 * arena.safety.collision_offset_m + kSlotSlackM;
  const double reach = 2.5 * arena.cell_size_m;  // only goals of nearby cells interact
  std::vector<Vec2d> push(goals.size());
  std::vector<Vec2d> initial(goals.size());
  for (size_t i = 0; i < goals.size(); ++i) initial[i] = goals[i].p;
  for (int iteration = 0; iteration < kSlotRelaxIterations; ++iteration) {
    bool moved = false;
    std::fill(push.begin(), push.end(), Vec2d{});
    for (size_t i = 0; i < goals.size(); ++i) {
      for (size_t j = i + 1; j < goals.size(); ++j) {
        const double dx = goals[i].p.x - goals[j].p.x;
        const double dy = goals[i].p.y - goals[j].p.y;
        const double d = std::hypot(dx, dy);
        // Robots of one cell keep at least the distance of their set's slots (pushes from other
        // cells must not fold the set); coincident goals (more than four in a cell) cannot be
        // separated.
        const bool same = goals[i].cell == goals[j].cell;
        const double want =
            same ? std::hypot(initial[i].x - initial[j].x, initial[i].y - initial[j].y) : spacing;
        if (d >= want - 1e-12 || d > reach || d < 1e-12) continue;
        const double k = (want - d) / 2 / d;
        push[i].x += k * dx;
        push[i].y += k * dy;
        push[j].x -= k * dx;
        push[j].y -= k * dy;
        moved = true;
      }
    }
    if (!moved) break;
    for (size_t i = 0; i < goals.size(); ++i) {
      goals[i].p = ClampToSlotBox(arena, forest_side, goals[i].cell,
                                  {goals[i].p.x + push[i].x, goals[i].p.y + push[i].y});
    }
  }
  for (const Goal& g : goals) {
    if (g.id == self_id) return g.p;
  }
  return goals[0].p;
}

double SlotHeading(const Arena& arena, int forest_side, Vec2i cell, Vec2d slot) {
  const Vec2d c = arena.CellCentre(forest_side, cell);
  if (std::hypot(slot.x - c.x, slot.y - c.y) < 0.01) return std::numbers::pi / 2;
  return std::atan2(slot.y - c.y, slot.x - c.x);
}

Vec2d RoomGoal(const Arena& arena, int forest_side, Vec2i cell, Vec2d slot, const Pose2& self,
               int self_id, std::span<const PeerPose> peers) {
  if (!arena.Arrived(forest_side, {self.x, self.y}, cell)) return slot;
  Vec2d g = slot;
  for (const PeerPose& p : peers) {
    if (p.id == self_id || !p.has_goal) continue;
    if (p.goal_cell == cell) continue;  // its cellmates take the slots of the same set
    if (arena.Arrived(forest_side, {p.pose.x, p.pose.y}, p.goal_cell)) continue;
    const double dx = self.x - p.pose.x;
    const double dy = self.y - p.pose.y;
    const double d = std::hypot(dx, dy);
    if (d >= kRoomRadiusM || d < 1e-9) continue;
    g.x += dx / d * (kRoomRadiusM - d);
    g.y += dy / d * (kRoomRadiusM - d);
  }
  return ClampToSlotBox(arena, forest_side, cell, g);
}

Vec2d StepGoal(const Arena& arena, int forest_side, Vec2i cell, Vec2d slot, const Pose2& self,
               int self_id, std::span<const PeerPose> peers, double step_time_s) {
  if (step_time_s < kSequenceAfterS) return slot;
  // The robots still out, in id order (this one included).
  std::array<int, 64> out_ids{};
  std::array<const PeerPose*, 64> out_pose{};
  int count = 0;
  const bool self_out = !arena.Arrived(forest_side, {self.x, self.y}, cell);
  if (self_out && arena.CellInside(forest_side, cell)) out_ids[count++] = self_id;
  for (const PeerPose& p : peers) {
    if (p.id == self_id || !p.has_goal || count == static_cast<int>(out_ids.size())) continue;
    if (arena.Arrived(forest_side, {p.pose.x, p.pose.y}, p.goal_cell)) continue;
    if (!arena.CellInside(forest_side, p.goal_cell)) continue;
    out_pose[count] = &p;
    out_ids[count++] = p.id;
  }
  if (count == 0) return slot;
  // Sort by id (insertion sort: a handful of robots).
  for (int i = 1; i < count; ++i) {
    for (int j = i; j > 0 && out_ids[j] < out_ids[j - 1]; --j) {
      std::swap(out_ids[j], out_ids[j - 1]);
      std::swap(out_pose[j], out_pose[j - 1]);
    }
  }
  const int turn = static_cast<int>((step_time_s - kSequenceAfterS) / kTurnS) % count;
  if (out_ids[turn] == self_id) return slot;
  const PeerPose& mover = *out_pose[turn];
  // The robot whose turn it is may be walled in by the robots parked in the cell it is leaving:
  // those give way too (they leave their squares for a while and come back on their own turns).
  const bool walled_in =
      cell != mover.goal_cell && arena.CellOf(forest_side, {mover.pose.x, mover.pose.y}) == cell;
  if (!self_out && !walled_in) {
    return RoomGoal(arena, forest_side, cell, slot, self, self_id, std::span(&mover, 1));
  }
  const double dx = self.x - mover.pose.x;
  const double dy = self.y - mover.pose.y;
  const double d = std::hypot(dx, dy);
  Vec2d g{self.x, self.y};
  if (d < kWaitRadiusM && d > 1e-9) {
    g.x += dx / d * (kWaitRadiusM - d);
    g.y += dy / d * (kWaitRadiusM - d);
  }
  return arena.ClampInside(g);
}

Vec2d CheckPoint(const SafetySpec& safety, const Pose2& p) {
  return {p.x + safety.collision_offset_m * std::cos(p.theta),
          p.y + safety.collision_offset_m * std::sin(p.theta)};
}

ValidityMonitor::ValidityMonitor(const Arena& arena) : arena_(arena) {}

void ValidityMonitor::Check(std::span<const Pose2> poses,
                            std::span<const VelocityCommand> commands) {
  ++v_.steps;
  const double r = arena_.vehicle.diameter_m / 2;
  bool centre_outside = false;
  bool wheel_over = false;
  for (size_t i = 0; i < poses.size(); ++i) {
    const Pose2& p = poses[i];
    if (p.x < arena_.x_min || p.x > arena_.x_max || p.y < arena_.y_min || p.y > arena_.y_max) {
      centre_outside = true;
    }
    if (p.x - r < arena_.x_min || p.x + r > arena_.x_max || p.y - r < arena_.y_min ||
        p.y + r > arena_.y_max) {
      ++v_.body_outside_violations;
    }
    if (i < commands.size() && arena_.vehicle.ExceedsWheelLimit(commands[i].v, commands[i].omega)) {
      wheel_over = true;
    }
    const Vec2d a = CheckPoint(arena_.safety, p);
    for (size_t j = i + 1; j < poses.size(); ++j) {
      const Vec2d b = CheckPoint(arena_.safety, poses[j]);
      const double d = std::hypot(a.x - b.x, a.y - b.y);
      v_.min_separation_m = std::min(v_.min_separation_m, d);
      if (d <= arena_.safety.collision_diameter_m) ++v_.collisions;
    }
  }
  if (centre_outside) ++v_.boundary_violations;
  if (wheel_over) ++v_.actuator_violations;
}

}  // namespace firefleet::core::robots
