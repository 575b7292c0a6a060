// The arena: how the lattice of SPEC §2 lies on a real floor, in metres, and the limits of the
// robots that drive on it. Read from an INI file (deploy/arenas/*.ini, docs/robots.md).
#pragma once

#include <cmath>
#include <string>

#include "runtime/core/geometry.h"

namespace firefleet::core::robots {

// A robot's pose in the arena frame: metres, and the heading in radians (0 = +x, CCW positive).
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
  friend constexpr bool operator==(const Pose2&, const Pose2&) = default;
};

// Unicycle limits and geometry (the Robotarium's GRITSBot by default): a differential drive
// whose wheels are limited, besides |v| and |omega| each.
struct VehicleSpec {
  double diameter_m = 0.11;          // body
  double max_linear_mps = 0.2;       // |v|
  double max_angular_radps = 3.6;    // |omega|
  double control_period_s = 0.033;   // one control step
  double wheel_radius_m = 0.016;     // drive wheel
  double base_length_m = 0.11;       // distance between the wheels
  // The wheel-speed limit (rad/s): max_linear_mps / wheel_radius_m (a wheel at it moves its side
  // of the robot at max_linear_mps).
  double MaxWheelSpeed() const { return max_linear_mps / wheel_radius_m; }
  // The speeds (rad/s) of the left and right wheel for (v m/s, omega rad/s):
  // (2 v -+ base_length omega) / (2 wheel_radius).
  double LeftWheel(double v, double omega) const {
    return (2.0 * v - base_length_m * omega) / (2.0 * wheel_radius_m);
  }
  double RightWheel(double v, double omega) const {
    return (2.0 * v + base_length_m * omega) / (2.0 * wheel_radius_m);
  }
  // True when (v, omega) drives a wheel over MaxWheelSpeed(): the Robotarium simulator's
  // actuator check, judged on the commanded velocity.
  bool ExceedsWheelLimit(double v, double omega) const {
    const double limit = MaxWheelSpeed();
    return std::abs(LeftWheel(v, omega)) > limit || std::abs(RightWheel(v, omega)) > limit;
  }
  friend bool operator==(const VehicleSpec&, const VehicleSpec&) = default;
};

// Robotarium-style validity checks (its simulator's counters).
struct SafetySpec {
  double collision_diameter_m = 0.135;  // two check points closer than this collide
  double collision_offset_m = 0.025;    // check point ahead of the centre, along the heading
  double safety_distance_m = 0.14;      // barrier certificate: kept between control points
  double barrier_gain = 10.0;           // gamma of the barrier condition (1/s)
  friend bool operator==(const SafetySpec&, const SafetySpec&) = default;
};

// How far inside the arrival square a sub-cell slot sits (metres): slack for the controller.
inline constexpr double kSlotSlackM = 0.003;
// Extra clearance (metres) between a slot and the walls beyond body radius + collision offset.
inline constexpr double kWallSlackM = 0.005;

struct Arena {
  // Bounds of the floor, arena frame (metres).
  double x_min = -1.6;
  double x_max = 1.6;
  double y_min = -1.0;
  double y_max = 1.0;
  // Lattice placement: agent-frame point (x, y) (SPEC §2: x = col + 1, y = H - row) maps to
  // origin + R(rotation) * cell_size * (x, y). With `centred`, origin is chosen (per forest side
  // N) so that the (N + 2) x (N + 2) agent frame, the forest and its one-cell rim, is centred.
  double cell_size_m = 1.0 / 6.0;
  bool centred = true;
  double origin_x = 0.0;  // metres of agent-frame point (0, 0) when !centred
  double origin_y = 0.0;
  double rotation_rad = 0.0;
  VehicleSpec vehicle;
  SafetySpec safety;
  // A robot has arrived in its commanded cell when its centre lies inside the cell's square
  // shrunk by this margin (negative: grown).
  double arrival_margin_m = 0.01;
  // fire_server --poses tracked: longest simulated time a step waits for arrival.
  double arrival_timeout_s = 30.0;

  // Throws firefleet::Error naming the first bad field (in INI terms, e.g. "vehicle.max_linear").
  // With forest_side > 0 also checks that that forest and its rim fit inside the bounds and that
  // the cell size honours the safety distance.
  void Validate(int forest_side = 0) const;

  // Metres of agent-frame cell `c` (its centre) for a forest of side `forest_side`.
  Vec2d CellCentre(int forest_side, Vec2i c) const;
  // The agent-frame cell whose square contains point p (metres).
  Vec2i CellOf(int forest_side, Vec2d p) const;
  // True when p (metres) lies inside cell c's square shrunk by arrival_margin_m.
  bool Arrived(int forest_side, Vec2d p, Vec2i c) const;
  // True when a robot centred in cell c stays inside the bounds (by its radius).
  bool CellInside(int forest_side, Vec2i c) const;

  // Metres of agent-frame point (0, 0) for a forest of side `forest_side`.
  Vec2d Origin(int forest_side) const;
  // Offset (metres, along each cell axis) of the corner slots of a shared cell: the arrival
  // square's half side minus kSlotSlackM.
  double SlotOffset() const { return cell_size_m / 2 - arrival_margin_m - kSlotSlackM; }
  // Closest distance (metres) a robot's controlled point (collision_offset_m ahead of its centre)
  // may come to a wall: body radius plus the offset (then the whole body is inside, any heading).
  double WallClearance() const { return vehicle.diameter_m / 2 + safety.collision_offset_m; }
  // The nearest point to p whose distance from every wall is at least WallClearance() +
  // kWallSlackM (the bounds shrunk for a goal).
  Vec2d ClampInside(Vec2d p) const;

  friend bool operator==(const Arena&, const Arena&) = default;
};

// Reads an arena INI file (sections [arena] [lattice] [vehicle] [safety] [arrival]; keys in
// docs/robots.md). Unknown keys, bad numbers and invalid values are errors naming file and key.
Arena LoadArenaFile(const std::string& path);
// The same from text (`name` is used in error messages).
Arena ParseArena(const std::string& text, const std::string& name);
// The effective arena as INI text that ParseArena reads back to an equal Arena.
std::string ArenaToIni(const Arena& arena);

}  // namespace firefleet::core::robots
