#include "runtime/core/robots/vehicle.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>

#include "runtime/core/check.h"
#include "runtime/core/enum_names.h"
#include "runtime/core/rng.h"
#include "runtime/core/robots/unicycle.h"

namespace firefleet::core::robots {

Pose2 IntegrateUnicycle(const Pose2& pose, const VelocityCommand& command, double dt_s) {
  const double th = pose.theta;
  const double dth = command.omega * dt_s;
  Pose2 out = pose;
  if (std::abs(dth) < 1e-9) {  // straight segment (the arc formula loses precision)
    out.x += command.v * dt_s * std::cos(th + dth / 2);
    out.y += command.v * dt_s * std::sin(th + dth / 2);
  } else {
    const double r = command.v / command.omega;
    out.x += r * (std::sin(th + dth) - std::sin(th));
    out.y -= r * (std::cos(th + dth) - std::cos(th));
  }
  out.theta = std::remainder(th + dth, 2 * std::numbers::pi);
  return out;
}

VelocityCommand SiToUnicycle(const Eigen::Vector2d& u, double theta, double offset_m) {
  const double c = std::cos(theta);
  const double s = std::sin(theta);
  return {c * u.x() + s * u.y(), (-s * u.x() + c * u.y()) / offset_m};
}

VelocityCommand ScaleToLimits(const VelocityCommand& command, const VehicleSpec& spec) {
  // The faster wheel of a differential drive turns at (|v| + |omega| L / 2) / r; it gets the
  // limit less kWheelLimitMargin, so that the wheel check (VehicleSpec::ExceedsWheelLimit, the
  // Robotarium's) never sees a command scaled to the limit round over it.
  const double wheel = (std::abs(command.v) + std::abs(command.omega) * spec.base_length_m / 2) /
                       spec.wheel_radius_m;
  const double scale = std::max({1.0, std::abs(command.v) / spec.max_linear_mps,
                                 std::abs(command.omega) / spec.max_angular_radps,
                                 wheel / (spec.MaxWheelSpeed() * (1.0 - kWheelLimitMargin))});
  return {command.v / scale, command.omega / scale};
}

SafetyFilter::SafetyFilter(const Arena& arena) : arena_(arena) { constraints_.reserve(16); }

Eigen::Vector2d SafetyFilter::Filter(const Eigen::Vector2d& u_nom, const Eigen::Vector2d& p_self,
                                     std::span<const Eigen::Vector2d> peer_points) {
  const double gamma = arena_.safety.barrier_gain;
  const double ds2 = arena_.safety.safety_distance_m * arena_.safety.safety_distance_m;
  const double c = arena_.WallClearance();
  constraints_.clear();
  for (const Eigen::Vector2d& q : peer_points) {
    const Eigen::Vector2d d = p_self - q;
    constraints_.push_back({2.0 * d, -gamma / 2.0 * (d.squaredNorm() - ds2)});
  }
  constraints_.push_back({{1, 0}, -gamma * (p_self.x() - (arena_.x_min + c))});
  constraints_.push_back({{-1, 0}, -gamma * ((arena_.x_max - c) - p_self.x())});
  constraints_.push_back({{0, 1}, -gamma * (p_self.y() - (arena_.y_min + c))});
  constraints_.push_back({{0, -1}, -gamma * ((arena_.y_max - c) - p_self.y())});

  const Eigen::Vector2d u = Solve(u_nom);
  const double wanted = 0.5 * u_nom.norm();
  if (u.norm() >= wanted || u_nom.norm() < 1e-6) return u;
  Eigen::Vector2d best = u;
  for (int k = 1; k <= 4; ++k) {  // right-hand rule: turn clockwise by 20 degrees at a time
    const double a = -k * 20.0 * std::numbers::pi / 180.0;
    const Eigen::Vector2d turned{std::cos(a) * u_nom.x() - std::sin(a) * u_nom.y(),
                                 std::sin(a) * u_nom.x() + std::cos(a) * u_nom.y()};
    const Eigen::Vector2d v = Solve(turned);
    if (v.norm() >= wanted) return v;
    if (v.norm() > best.norm()) best = v;
  }
  return best;
}

Eigen::Vector2d SafetyFilter::Solve(const Eigen::Vector2d& u_nom) {
  const QpResult r = SolveQp2(u_nom, constraints_);
  if (r.status == QpStatus::kInfeasible) ++infeasible_;
  return r.u;
}

namespace {

// Standard normal draws (Box-Muller) from the project's generator, so a seed replays.
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : rng_(seed) {}
  double operator()(double sd) {
    if (sd == 0.0) return 0.0;
    const double u1 = 1.0 - rng_.UniformDouble();  // (0, 1]
    const double u2 = rng_.UniformDouble();
    return sd * std::sqrt(-2.0 * std::log(u1)) * std::cos(2 * std::numbers::pi * u2);
  }

 private:
  Rng rng_;
};

class SimulatedUnicycle final : public UnicyclePlant {
 public:
  explicit SimulatedUnicycle(const VehicleNoise& noise) : noise_(noise), gauss_(noise.seed) {}
  void Place(const Pose2& start) override {
    true_ = start;
    Measure();
  }
  void Apply(const VelocityCommand& command, double dt_s) override {
    const VelocityCommand applied{command.v + gauss_(noise_.actuation_v),
                                  command.omega + gauss_(noise_.actuation_omega)};
    true_ = IntegrateUnicycle(true_, applied, dt_s);
    Measure();
  }
  Pose2 MeasuredPose() const override { return measured_; }
  Pose2 TruePose() const override { return true_; }

 private:
  void Measure() {
    measured_ = {true_.x + gauss_(noise_.pose_xy), true_.y + gauss_(noise_.pose_xy),
                 true_.theta + gauss_(noise_.pose_theta)};
  }

  VehicleNoise noise_;
  Gaussian gauss_;
  Pose2 true_;
  Pose2 measured_;
};

class UnicycleVehicle final : public Vehicle {
 public:
  UnicycleVehicle(const Arena& arena, int self_id, std::unique_ptr<UnicyclePlant> plant)
      : arena_(arena), self_id_(self_id), plant_(std::move(plant)), filter_(arena) {
    FIREFLEET_THROW_UNLESS(plant_ != nullptr, "unicycle vehicle ", self_id, ": no plant");
    FIREFLEET_THROW_UNLESS(arena.safety.collision_offset_m > 0,
                           "the unicycle vehicle needs safety.collision_offset > 0 (its "
                           "controlled point), got ",
                           arena.safety.collision_offset_m);
    peer_points_.reserve(16);
  }
  std::string_view name() const override { return VehicleKindName(VehicleKind::kUnicycle); }
  void Reset(const Pose2& start) override {
    plant_->Place(start);
    goal_ = {start.x, start.y};
  }
  void SetGoal(Vec2d goal) override { goal_ = goal; }
  void SetParkHeading(double theta_rad) override { park_heading_ = theta_rad; }
  VelocityCommand Tick(std::span<const PeerPose> peers) override {
    const Pose2 me = plant_->MeasuredPose();
    const double l = arena_.safety.collision_offset_m;
    peer_points_.clear();
    for (const PeerPose& peer : peers) {
      if (peer.id == self_id_) continue;
      peer_points_.push_back(ControlPoint(peer.pose, l));
    }
    // Steer the centre to the goal through the controlled point (exact for the point).
    const Eigen::Vector2d to_goal{goal_.x - me.x, goal_.y - me.y};
    const double distance = to_goal.norm();
    Eigen::Vector2d u_nom = kGoToGain * to_goal;
    if (distance < kAlignRadiusM) u_nom = ParkVelocity(me, to_goal, l, park_heading_);
    const double cap = arena_.vehicle.max_linear_mps;
    if (u_nom.norm() > cap) u_nom *= cap / u_nom.norm();
    Eigen::Vector2d u = filter_.Filter(u_nom, ControlPoint(me, l), peer_points_);
    if (distance < kAlignRadiusM && u.norm() < 0.5 * u_nom.norm()) {
      // Blocked next to the goal: turn on the spot towards the parking heading first (the
      // check point swings away from the robot in front, then the last centimetres are free).
      const double error = std::remainder(park_heading_ - me.theta, 2 * std::numbers::pi);
      const double omega = std::clamp(kParkAlpha * error, -arena_.vehicle.max_angular_radps,
                                      arena_.vehicle.max_angular_radps);
      const Eigen::Vector2d turn =
          l * omega * Eigen::Vector2d{-std::sin(me.theta), std::cos(me.theta)};
      if (turn.norm() > 1e-6) {
        const Eigen::Vector2d ut = filter_.Filter(turn, ControlPoint(me, l), peer_points_);
        if (ut.norm() >= 0.5 * turn.norm()) u = ut;
      }
    }
    const VelocityCommand command = ScaleToLimits(SiToUnicycle(u, me.theta, l), arena_.vehicle);
    plant_->Apply(command, arena_.vehicle.control_period_s);
    return command;
  }
  Pose2 pose() const override { return plant_->MeasuredPose(); }
  Pose2 true_pose() const override { return plant_->TruePose(); }
  bool Arrived() const override {
    const Pose2 p = pose();
    return std::hypot(p.x - goal_.x, p.y - goal_.y) <= kGoalToleranceM;
  }
  double control_period_s() const override { return arena_.vehicle.control_period_s; }

 private:
  // Pose regulation near the goal (the polar controller of Aicardi et al. 1995, forwards or
  // backwards): reaches the goal at heading kParkHeadingRad, as the controlled point's velocity.
  static Eigen::Vector2d ParkVelocity(const Pose2& me, const Eigen::Vector2d& to_goal, double l,
                                      double park_heading) {
    constexpr double kPi = std::numbers::pi;
    const double rho = to_goal.norm();
    const double bearing = std::atan2(to_goal.y(), to_goal.x());
    double heading = me.theta;
    double direction = 1.0;
    double alpha = std::remainder(bearing - heading, 2 * kPi);
    double target = park_heading;
    if (std::abs(alpha) > kPi / 2) {  // closer backwards: the rear is the front
      direction = -1.0;
      heading += kPi;
      target += kPi;
      alpha = std::remainder(bearing - heading, 2 * kPi);
    }
    const double beta = std::remainder(target - heading - alpha, 2 * kPi);
    const double v = direction * kParkRho * rho;
    const double omega = kParkAlpha * alpha + kParkBeta * beta;
    const Eigen::Vector2d e{std::cos(me.theta), std::sin(me.theta)};
    const Eigen::Vector2d e_perp{-e.y(), e.x()};
    return v * e + l * omega * e_perp;
  }

  static Eigen::Vector2d ControlPoint(const Pose2& p, double l) {
    return {p.x + l * std::cos(p.theta), p.y + l * std::sin(p.theta)};
  }

  Arena arena_;
  int self_id_;
  std::unique_ptr<UnicyclePlant> plant_;
  SafetyFilter filter_;
  Vec2d goal_;
  double park_heading_ = kParkHeadingRad;
  std::vector<Eigen::Vector2d> peer_points_;
};

// SPEC §2's instant move: the pose jumps to the goal at the first Tick after SetGoal.
class LatticeVehicle final : public Vehicle {
 public:
  explicit LatticeVehicle(const Arena& arena) : period_s_(arena.vehicle.control_period_s) {}
  std::string_view name() const override { return VehicleKindName(VehicleKind::kLattice); }
  void Reset(const Pose2& start) override {
    pose_ = start;
    goal_ = {start.x, start.y};
  }
  void SetGoal(Vec2d goal) override { goal_ = goal; }
  VelocityCommand Tick(std::span<const PeerPose>) override {
    pose_.x = goal_.x;
    pose_.y = goal_.y;
    return {};
  }
  Pose2 pose() const override { return pose_; }
  bool Arrived() const override { return pose_.x == goal_.x && pose_.y == goal_.y; }
  double control_period_s() const override { return period_s_; }

 private:
  double period_s_;
  Pose2 pose_;
  Vec2d goal_;
};

}  // namespace

std::unique_ptr<UnicyclePlant> MakeSimulatedUnicycle(const VehicleNoise& noise) {
  return std::make_unique<SimulatedUnicycle>(noise);
}

std::unique_ptr<Vehicle> MakeUnicycleVehicle(const Arena& arena, int self_id,
                                             std::unique_ptr<UnicyclePlant> plant) {
  return std::make_unique<UnicycleVehicle>(arena, self_id, std::move(plant));
}

void SetActuationNoise(VehicleNoise& noise, double v_sd_mps, const VehicleSpec& spec) {
  noise.actuation_v = v_sd_mps;
  noise.actuation_omega = v_sd_mps / (spec.base_length_m / 2);
}

namespace {
constexpr EnumName<VehicleKind> kVehicleKinds[] = {{VehicleKind::kLattice, "lattice"},
                                                   {VehicleKind::kUnicycle, "unicycle"}};
}  // namespace

const char* VehicleKindName(VehicleKind kind) { return NameOf<VehicleKind>(kVehicleKinds, kind); }

VehicleKind ParseVehicleKind(std::string_view name) {
  return ParseName<VehicleKind>(kVehicleKinds, name, "--vehicle");
}

std::unique_ptr<Vehicle> MakeVehicle(VehicleKind kind, const Arena& arena, int self_id,
                                     const VehicleNoise& noise) {
  switch (kind) {
    case VehicleKind::kLattice: break;
    case VehicleKind::kUnicycle:
      return MakeUnicycleVehicle(arena, self_id, MakeSimulatedUnicycle(noise));
  }
  return std::make_unique<LatticeVehicle>(arena);
}

}  // namespace firefleet::core::robots
