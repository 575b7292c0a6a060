// The pieces of the unicycle vehicle (vehicle.h), exposed for tests and for drivers that reuse
// them: exact kinematics, the single-integrator to unicycle mapping, the limits, and the
// decentralised barrier-certificate filter.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

#include "runtime/core/robots/arena.h"
#include "runtime/core/robots/qp.h"
#include "runtime/core/robots/vehicle.h"

namespace firefleet::core::robots {

// The pose after applying `command` for dt_s seconds: x' = v cos(theta), y' = v sin(theta),
// theta' = omega, integrated exactly (a circular arc; a segment when omega is ~0).
Pose2 IntegrateUnicycle(const Pose2& pose, const VelocityCommand& command, double dt_s);

// (v, omega) that moves the point `offset_m` ahead of the centre with velocity u (m/s):
// v = [cos, sin] . u, omega = [-sin, cos] . u / offset_m. offset_m > 0.
VelocityCommand SiToUnicycle(const Eigen::Vector2d& u, double theta, double offset_m);

// Relative margin below the wheel-speed limit that ScaleToLimits keeps.
inline constexpr double kWheelLimitMargin = 1e-6;

// Scales v and omega by one factor so that |v| <= max_linear_mps, |omega| <= max_angular_radps
// and both wheels turn at most (1 - kWheelLimitMargin) MaxWheelSpeed() (the direction the
// controlled point moves in is kept: u scales by the same factor).
VelocityCommand ScaleToLimits(const VelocityCommand& command, const VehicleSpec& spec);

// The go-to-point gain (1/s): u_nom = kGoToGain * (goal - centre), capped at max_linear_mps.
inline constexpr double kGoToGain = 4.0;
// Vehicle::Arrived() of the unicycle: centre within this distance (m) of the goal.
inline constexpr double kGoalToleranceM = 0.01;
// Parking: within kAlignRadiusM of its goal a robot regulates its pose (polar controller, gains
// kParkRho > 0, kParkAlpha > kParkRho, kParkBeta < 0) to the common heading kParkHeadingRad,
// so parked robots' controlled points are as far apart as their centres (three or four robots
// can share a cell). Starts use the same heading.
inline constexpr double kAlignRadiusM = 0.05;
inline constexpr double kParkHeadingRad = 1.5707963267948966;
inline constexpr double kParkRho = 3.0;
inline constexpr double kParkAlpha = 8.0;
inline constexpr double kParkBeta = -2.0;

// Decentralised barrier certificate of one robot. For each peer j, with p the controlled points
// and h_ij = |p_i - p_j|^2 - d_s^2 (d_s = safety_distance_m), robot i takes half the
// responsibility: 2 (p_i - p_j)^T u_i >= -gamma / 2 * h_ij. For each wall, with c =
// Arena::WallClearance(), e.g. h = p_x - (x_min + c): u_x >= -gamma * h (the whole body stays
// inside, whatever the heading). u_i = argmin |u - u_nom|^2 over these (SolveQp2).
// Right-hand rule: when the filtered velocity keeps less than half of |u_nom| (the robots jam),
// u_nom is turned clockwise by 20, 40, 60, 80 degrees and the first rotation that keeps half is
// taken (else the fastest of them).
class SafetyFilter {
 public:
  explicit SafetyFilter(const Arena& arena);
  // The safe velocity (m/s) of the controlled point p_self given the peers' controlled points.
  // Allocates only when there are more peers than ever before.
  Eigen::Vector2d Filter(const Eigen::Vector2d& u_nom, const Eigen::Vector2d& p_self,
                         std::span<const Eigen::Vector2d> peer_points);
  // Times the QP was infeasible (the robot stopped), since construction.
  long infeasible() const { return infeasible_; }

 private:
  Eigen::Vector2d Solve(const Eigen::Vector2d& u_nom);

  Arena arena_;
  std::vector<HalfPlane> constraints_;
  long infeasible_ = 0;
};

}  // namespace firefleet::core::robots
