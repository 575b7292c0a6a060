// The vehicle layer below an agent's brain: the brain picks a lattice move, the vehicle turns the
// goal (metres) into motion and reports the pose. `lattice` is the instant move of SPEC §2; a
// simulated unicycle and real drivers (Robotarium API, ROS 2 cmd_vel bridge, PX4 offboard) are
// more implementations of the same interface (docs/robots.md).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "runtime/core/robots/arena.h"

namespace firefleet::core::robots {

// What a robot hears of another (its pose broadcast, every control step).
struct PeerPose {
  int id = -1;
  Pose2 pose;
  Vec2i goal_cell;  // the cell that robot was commanded to
  bool has_goal = false;
  // Where it stood (metres, arena frame) when its current move was commanded (at an episode's
  // start: its start point). SlotGoal gives a shared cell's slots to the robots by these points;
  // without one (has_from false for any robot of the cell) the slots go in id order.
  Vec2d from;
  bool has_from = false;
};

// The velocity a vehicle applied in one control step (unicycle: v m/s, omega rad/s).
struct VelocityCommand {
  double v = 0.0;
  double omega = 0.0;
};

class Vehicle {
 public:
  virtual ~Vehicle() = default;
  virtual std::string_view name() const = 0;
  // Puts the robot at `start` before an episode (simulated: placed; a real driver drives there
  // and returns once it has arrived).
  virtual void Reset(const Pose2& start) = 0;
  // The point to drive to (metres, arena frame).
  virtual void SetGoal(Vec2d goal) = 0;
  // The heading (radians) to hold once at the goal (SlotHeading; the unicycle parks at it, the
  // default is pi/2). Vehicles without a heading ignore it.
  virtual void SetParkHeading(double /*theta_rad*/) {}
  // One control step of control_period_s(): reads the pose, computes the command, filters it
  // through the safety filter with the poses heard from the other robots, applies it. Returns
  // the command applied.
  virtual VelocityCommand Tick(std::span<const PeerPose> peers) = 0;
  // The current (tracked or estimated) pose: what the robot itself and its peers see.
  virtual Pose2 pose() const = 0;
  // The ground truth where a simulation knows it (validity checks, distance driven); a real
  // robot has only pose().
  virtual Pose2 true_pose() const { return pose(); }
  // True when the pose is at the goal (within the vehicle's own tolerance).
  virtual bool Arrived() const = 0;
  virtual double control_period_s() const = 0;
};

// Optional seeded noise of a simulated vehicle (standard deviations; 0 = noise-free).
struct VehicleNoise {
  double actuation_v = 0.0;      // m/s added to v
  double actuation_omega = 0.0;  // rad/s added to omega
  double pose_xy = 0.0;          // m added to the reported x, y
  double pose_theta = 0.0;       // rad added to the reported theta
  std::uint64_t seed = 0;
};

// Sets `noise`'s actuation noise from one figure, --actuation-noise V (m/s): sd V on v and
// V / (base_length / 2) rad/s on omega, for a differential drive of `spec`. Why that ratio: the
// noise is the wheels'. Wheel rims off by independent errors of sd s give v = (r + l) / 2 an sd
// of s / sqrt(2) and omega = (r - l) / base_length an sd of sqrt(2) s / base_length, which is
// sd(v) / (base_length / 2) -- 18.2 rad/s per m/s on the GRITSBot (base 0.11 m). `sim --arena`
// and the uav_agent process both call this, so one V means one noise in-process and over DDS.
void SetActuationNoise(VehicleNoise& noise, double v_sd_mps, const VehicleSpec& spec);

// The plant below a unicycle vehicle: the one piece a real driver replaces. The controller and
// the barrier filter (MakeUnicycleVehicle) only send (v, omega) and read the pose, so
//   - the Robotarium: Apply = set_velocities + step(), MeasuredPose = get_poses();
//   - ROS 2: Apply publishes geometry_msgs/Twist on cmd_vel (linear.x = v, angular.z = omega)
//     and waits one period; MeasuredPose is the latest odometry / motion-capture pose;
//   - PX4 offboard: Apply sends a body-rate/velocity setpoint (TrajectorySetpoint, yaw rate =
//     omega), MeasuredPose reads VehicleLocalPosition + attitude yaw;
// are each one more UnicyclePlant (docs/robots.md).
class UnicyclePlant {
 public:
  virtual ~UnicyclePlant() = default;
  // Puts the robot at `start` (simulated: placed; real: drive there, return when there).
  virtual void Place(const Pose2& start) = 0;
  // Applies (v m/s, omega rad/s) for `dt_s` seconds (one control period) and returns.
  virtual void Apply(const VelocityCommand& command, double dt_s) = 0;
  // The pose as measured (with the noise of the measurement).
  virtual Pose2 MeasuredPose() const = 0;
  // Ground truth where known (simulation), else MeasuredPose().
  virtual Pose2 TruePose() const { return MeasuredPose(); }
};

// The simulated plant: x' = v cos(theta), y' = v sin(theta), theta' = omega integrated exactly
// over dt_s (arcs), with the optional seeded noise (actuation added to the applied command, pose
// noise added to every measurement).
std::unique_ptr<UnicyclePlant> MakeSimulatedUnicycle(const VehicleNoise& noise = {});

// A plant whose pose comes from outside: another simulator or a testbed that this process does
// not drive itself (the Robotarium's get_poses() / set_velocities()). The caller sets the
// measured pose before each control step; Apply keeps the command for the caller to send.
class ExternalPlant final : public UnicyclePlant {
 public:
  void Place(const Pose2& start) override { pose_ = start; }
  void Apply(const VelocityCommand& command, double /*dt_s*/) override { command_ = command; }
  Pose2 MeasuredPose() const override { return pose_; }
  void SetMeasured(const Pose2& pose) { pose_ = pose; }
  const VelocityCommand& command() const { return command_; }

 private:
  Pose2 pose_;
  VelocityCommand command_;
};

// The unicycle vehicle over any plant: go-to-point control of the point collision_offset_m
// ahead of the centre (steering the centre to the goal), the decentralised barrier certificate
// against the peers' poses and the walls (a 2-D QP, qp.h), a right-hand rule when blocked, the
// single-integrator to unicycle mapping and v, omega scaled together into the limits.
std::unique_ptr<Vehicle> MakeUnicycleVehicle(const Arena& arena, int self_id,
                                             std::unique_ptr<UnicyclePlant> plant);

// The vehicle below an agent's brain (docs/robots.md, option --vehicle).
enum class VehicleKind {
  kLattice,   // instant: the pose jumps to the goal (SPEC §2's move; no poses on the wire)
  kUnicycle,  // simulated kinematics, go-to-point control, decentralised barrier certificate
};
// "lattice" or "unicycle".
const char* VehicleKindName(VehicleKind kind);
// Parses "lattice" or "unicycle"; throws firefleet::Error "unknown --vehicle 'x' (expected
// lattice or unicycle)" otherwise.
VehicleKind ParseVehicleKind(std::string_view name);

// A simulated vehicle of `kind` (the unicycle over MakeSimulatedUnicycle(noise)). `self_id`
// identifies this robot among its peers.
std::unique_ptr<Vehicle> MakeVehicle(VehicleKind kind, const Arena& arena, int self_id,
                                     const VehicleNoise& noise = {});

}  // namespace firefleet::core::robots
