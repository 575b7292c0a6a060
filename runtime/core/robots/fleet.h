// Fleet-level pieces shared by the onboard vehicle layer, the tracker and the in-process tracked
// run: where in a shared cell each robot parks, and the Robotarium-style validity counters.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <vector>

#include "runtime/core/robots/arena.h"
#include "runtime/core/robots/vehicle.h"

namespace firefleet::core::robots {

// Rounds of the goal relaxation of SlotGoal.
inline constexpr int kSlotRelaxIterations = 30;

// The point (metres) robot `self_id` drives to in its commanded cell `cell`, given what it hears
// of the others: the centre when it is alone in the cell, else a sub-cell corner slot (opposite
// corners for two, the pair farther from the neighbouring cells' goals), away from the walls;
// then goals of nearby cells closer than safety_distance + 2 collision_offset push each other
// apart inside their cells' arrival squares (kSlotRelaxIterations rounds). Every robot computes
// the same goals from the same information (ids and goal cells, not poses), in any order heard.
// The robots of a shared cell take its slots in the order of the directions they come from
// (PeerPose::from; `self_from`, else the entry of `self_id` in `peers`, gives this robot's):
// the assignment with the least summed distance from where they stood when commanded.
// Allocates (O(robots) scratch); O(robots^2) per round.
Vec2d SlotGoal(const Arena& arena, int forest_side, int self_id, Vec2i cell,
               std::span<const PeerPose> peers, std::optional<Vec2d> self_from = std::nullopt);

// The heading (radians) a robot parks at on `slot` of `cell`: facing away from the cell's centre
// (so the check points of robots sharing a cell lie farther apart than their centres), pi/2 at
// the centre.
double SlotHeading(const Arena& arena, int forest_side, Vec2i cell, Vec2d slot);

// Radius (metres, between centres) within which an arrived robot makes room for one that has
// not arrived.
inline constexpr double kRoomRadiusM = 0.3;

// The point an arrived robot `self_id` (pose `self`, commanded to `cell`, slot `slot` from
// SlotGoal) drives to to make room: the slot pushed away from every robot of `peers` within
// kRoomRadiusM that has not arrived in its own commanded cell (as its pose and goal cell say) and
// is bound for another cell, by kRoomRadiusM minus the distance, then kept inside the slot box
// of its cell (so it stays arrived). Cellmates are not pushed away from: they take the slots of
// the same set. Before the robot has arrived: the slot.
Vec2d RoomGoal(const Arena& arena, int forest_side, Vec2i cell, Vec2d slot, const Pose2& self,
               int self_id, std::span<const PeerPose> peers);

// The deadlock fallback of a lattice step: after kSequenceAfterS seconds the robots that are
// still out (not inside their arrival squares) and can arrive (their commanded cell is
// Arena::CellInside) take turns, in id order, kTurnS seconds each, until none is out.
inline constexpr double kSequenceAfterS = 4.5;
inline constexpr double kTurnS = 8.0;
// Radius (metres, between centres) a robot that gives way keeps from the robot whose turn it is.
inline constexpr double kWaitRadiusM = 0.35;

// The point robot `self_id` (pose `self`, commanded to `cell`, slot `slot`) drives to at this
// control step, `step_time_s` seconds after its move was commanded:
//   - for the first kSequenceAfterS seconds, and whenever nobody is out: its slot;
//   - then the robot whose turn it is drives to its slot; the other robots that are out give
//     way: their goal is their own position pushed away from it by kWaitRadiusM minus the
//     distance (inside the floor), or they hold still;
//   - arrived robots make room for it (RoomGoal with that robot alone), except that the robots
//     parked in the cell it stands in, when that is not its goal cell, give way as above (it is
//     walled in by them; they come back on their own turns).
// Every robot derives the turn from what it hears (ids, poses, goal cells) and its own step
// clock, so it must be re-evaluated every control step (a peer's stale goal cell just after a
// new move is then corrected as soon as it is heard). O(robots) per call, no allocation.
Vec2d StepGoal(const Arena& arena, int forest_side, Vec2i cell, Vec2d slot, const Pose2& self,
               int self_id, std::span<const PeerPose> peers, double step_time_s);

// Counters of the Robotarium simulator's validity check (ARobotarium._validate of
// robotarium_python_simulator 2.1), over control steps, counted as it counts them.
struct Validity {
  // Pairs of robots whose check points are at most collision_diameter_m apart, per step.
  std::int64_t collisions = 0;
  // Control steps in which some robot's centre lies outside the bounds.
  std::int64_t boundary_violations = 0;
  // Control steps in which some robot's commanded (v, omega) drives a wheel over
  // VehicleSpec::MaxWheelSpeed().
  std::int64_t actuator_violations = 0;
  // Stricter than the Robotarium: robots whose body (the disc of vehicle.diameter) leaves the
  // bounds, per robot and step.
  std::int64_t body_outside_violations = 0;
  double min_separation_m = std::numeric_limits<double>::infinity();  // between check points
  std::int64_t steps = 0;
};

class ValidityMonitor {
 public:
  explicit ValidityMonitor(const Arena& arena);
  // One control step: every live robot's pose and the command it was given (same order).
  void Check(std::span<const Pose2> poses, std::span<const VelocityCommand> commands);
  const Validity& validity() const { return v_; }

 private:
  Arena arena_;
  Validity v_;
};

// The collision check point of a robot (collision_offset_m ahead of its centre).
Vec2d CheckPoint(const SafetySpec& safety, const Pose2& p);

}  // namespace firefleet::core::robots
