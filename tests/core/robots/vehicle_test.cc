#include "runtime/core/robots/vehicle.h"

#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "runtime/core/check.h"
#include "runtime/core/robots/fleet.h"
#include "runtime/core/robots/unicycle.h"

namespace firefleet::core::robots {
namespace {

const char* const kPreset = FIREFLEET_SOURCE_ROOT "/deploy/arenas/robotarium.ini";
constexpr double kPi = std::numbers::pi;

// Robots stepped together as RunTrackedEpisode steps them (each sees the others' poses of the
// previous control step), with the validity counters over every step.
struct Fleet {
  explicit Fleet(const Arena& a) : arena(a), monitor(a) {}
  void Add(const Pose2& start) {
    const int id = static_cast<int>(vehicles.size());
    vehicles.push_back(MakeVehicle(VehicleKind::kUnicycle, arena, id));
    vehicles.back()->Reset(start);
    peers.push_back({id, start, {}, false});
  }
  // Steps until `done()` holds or `limit_s` simulated seconds pass; returns the time taken.
  template <typename Done>
  double Run(double limit_s, Done done) {
    const double dt = arena.vehicle.control_period_s;
    std::vector<Pose2> poses(vehicles.size());
    std::vector<VelocityCommand> commands(vehicles.size());
    double t = 0;
    while (!done() && t < limit_s) {
      for (size_t k = 0; k < vehicles.size(); ++k) peers[k].pose = vehicles[k]->pose();
      for (size_t k = 0; k < vehicles.size(); ++k) commands[k] = vehicles[k]->Tick(peers);
      for (size_t k = 0; k < vehicles.size(); ++k) poses[k] = vehicles[k]->true_pose();
      monitor.Check(poses, commands);
      t += dt;
    }
    return t;
  }
  bool AllArrived() const {
    for (const auto& v : vehicles) {
      if (!v->Arrived()) return false;
    }
    return true;
  }
  void ExpectValid() const {
    const Validity& v = monitor.validity();
    EXPECT_EQ(v.collisions, 0);
    EXPECT_EQ(v.boundary_violations, 0);
    EXPECT_EQ(v.actuator_violations, 0);
    EXPECT_GE(v.min_separation_m, arena.safety.collision_diameter_m);
  }

  Arena arena;
  std::vector<std::unique_ptr<Vehicle>> vehicles;
  std::vector<PeerPose> peers;
  ValidityMonitor monitor;
};

TEST(IntegrateUnicycle, AQuarterCircleEndsWhereGeometrySays) {
  // v = 0.1 m/s, omega = pi/2 rad/s for 1 s: a quarter circle of radius 0.2 / pi.
  const Pose2 end = IntegrateUnicycle({0, 0, 0}, {0.1, kPi / 2}, 1.0);
  const double r = 0.1 / (kPi / 2);
  EXPECT_NEAR(end.x, r, 1e-12);
  EXPECT_NEAR(end.y, r, 1e-12);
  EXPECT_NEAR(end.theta, kPi / 2, 1e-12);
  const Pose2 straight = IntegrateUnicycle({1, 2, kPi / 4}, {0.2, 0}, 0.5);
  EXPECT_NEAR(straight.x, 1 + 0.1 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(straight.y, 2 + 0.1 / std::sqrt(2.0), 1e-12);
}

TEST(ScaleToLimits, ScalesSpeedAndTurnRateTogetherIntoTheWheelLimits) {
  const VehicleSpec spec;
  // The faster wheel of (0.1, 7.2) moves at 0.1 + 7.2 * 0.055 = 0.496 m/s: scaled by 2.48.
  const VelocityCommand c = ScaleToLimits({0.1, 7.2}, spec);
  EXPECT_NEAR(c.v / c.omega, 0.1 / 7.2, 1e-12);  // one factor: the direction is kept
  EXPECT_NEAR(std::abs(c.v) + std::abs(c.omega) * spec.base_length_m / 2, 0.2, 1e-6);
  EXPECT_FALSE(spec.ExceedsWheelLimit(c.v, c.omega));
  // Inside every limit: unchanged.
  const VelocityCommand same = ScaleToLimits({-0.1, 1.0}, spec);
  EXPECT_EQ(same.v, -0.1);
  EXPECT_EQ(same.omega, 1.0);
  // The command the Robotarium flagged: v = -0.09 with omega = 3.6 (a wheel at 0.288 m/s).
  const VelocityCommand flagged = ScaleToLimits({-0.09, 3.6}, spec);
  EXPECT_FALSE(spec.ExceedsWheelLimit(flagged.v, flagged.omega));
  EXPECT_NEAR(flagged.omega / 3.6, flagged.v / -0.09, 1e-12);
  // Random commands: never over a wheel limit afterwards, never scaled up.
  std::uint64_t x = 12345;
  for (int i = 0; i < 10000; ++i) {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    const double v = (static_cast<double>(x >> 11) / 9007199254740992.0 - 0.5) * 2.0;
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    const double w = (static_cast<double>(x >> 11) / 9007199254740992.0 - 0.5) * 40.0;
    const VelocityCommand s = ScaleToLimits({v, w}, spec);
    ASSERT_FALSE(spec.ExceedsWheelLimit(s.v, s.omega)) << v << " " << w;
    ASSERT_LE(std::abs(s.v), std::abs(v));
    ASSERT_LE(std::abs(s.omega), std::abs(w));
  }
}

TEST(Unicycle, ReachesAGoalWithinToleranceInBoundedTimeFromEveryHeading) {
  const Arena arena = LoadArenaFile(kPreset);
  for (int i = 0; i < 8; ++i) {
    Fleet fleet(arena);
    fleet.Add({-0.3, -0.2, -kPi + i * kPi / 4});
    fleet.vehicles[0]->SetGoal({0.2, 0.3});  // 0.71 m away: 3.5 s at full speed
    const double t = fleet.Run(8.0, [&] { return fleet.AllArrived(); });
    EXPECT_TRUE(fleet.AllArrived()) << "heading " << i;
    EXPECT_LT(t, 6.0) << "heading " << i;
    const Pose2 p = fleet.vehicles[0]->pose();
    EXPECT_LE(std::hypot(p.x - 0.2, p.y - 0.3), kGoalToleranceM);
    fleet.ExpectValid();
  }
}

TEST(Unicycle, AHeadOnSwapOfTwoRobotsKeepsTheirSeparation) {
  const Arena arena = LoadArenaFile(kPreset);
  Fleet fleet(arena);
  fleet.Add({-0.4, 0.0, 0.0});
  fleet.Add({0.4, 0.0, kPi});
  fleet.vehicles[0]->SetGoal({0.4, 0.0});
  fleet.vehicles[1]->SetGoal({-0.4, 0.0});
  fleet.Run(20.0, [&] { return fleet.AllArrived(); });
  EXPECT_TRUE(fleet.AllArrived());
  fleet.ExpectValid();
}

TEST(Unicycle, ACrossingOfFourRobotsKeepsTheirSeparation) {
  const Arena arena = LoadArenaFile(kPreset);
  Fleet fleet(arena);
  const double r = 0.45;
  for (int k = 0; k < 4; ++k) {
    const double a = k * kPi / 2;
    fleet.Add({r * std::cos(a), r * std::sin(a), a + kPi});
  }
  for (int k = 0; k < 4; ++k) {
    const Pose2 start = fleet.vehicles[(k + 2) % 4]->pose();
    fleet.vehicles[k]->SetGoal({start.x, start.y});
  }
  fleet.Run(30.0, [&] { return fleet.AllArrived(); });
  EXPECT_TRUE(fleet.AllArrived());
  fleet.ExpectValid();
}

TEST(Unicycle, TheBoundaryBarrierKeepsTheBodyInsideAGoalBeyondTheWall) {
  const Arena arena = LoadArenaFile(kPreset);
  Fleet fleet(arena);
  fleet.Add({0.0, 0.8, kPi / 2});
  fleet.vehicles[0]->SetGoal({0.0, 1.5});
  fleet.Run(5.0, [] { return false; });
  EXPECT_FALSE(fleet.AllArrived());
  fleet.ExpectValid();
  EXPECT_GT(fleet.vehicles[0]->pose().y, 0.85);  // it got close to the wall
}

TEST(Unicycle, TwoAgentsSentIntoTheSameCellNeverCollideAndBothArrive) {
  const Arena arena = LoadArenaFile(kPreset);
  const int side = 10;
  // From the left and right neighbours, and from two diagonal neighbours, into cell (5, 5).
  const std::vector<std::pair<Vec2i, Vec2i>> starts = {
      {{4, 5}, {6, 5}}, {{4, 4}, {6, 6}}, {{5, 4}, {5, 6}}, {{4, 6}, {5, 6}}};
  for (const auto& [a, b] : starts) {
    Fleet fleet(arena);
    for (const Vec2i s : {a, b}) {
      const Vec2d p = arena.CellCentre(side, s);
      fleet.Add({p.x, p.y, kPi / 2});
    }
    for (PeerPose& p : fleet.peers) {
      p.goal_cell = {5, 5};
      p.has_goal = true;
    }
    for (int k = 0; k < 2; ++k) {
      fleet.vehicles[k]->SetGoal(SlotGoal(arena, side, k, {5, 5}, fleet.peers));
    }
    const auto in_cell = [&] {
      for (const auto& v : fleet.vehicles) {
        if (!arena.Arrived(side, {v->pose().x, v->pose().y}, {5, 5})) return false;
      }
      return true;
    };
    fleet.Run(10.0, in_cell);
    EXPECT_TRUE(in_cell()) << a.x << "," << a.y << " and " << b.x << "," << b.y;
    fleet.Run(5.0, [&] { return fleet.AllArrived(); });  // and they settle at their slots
    EXPECT_TRUE(fleet.AllArrived());
    fleet.ExpectValid();
  }
}

// Robots at the centres of `starts` all commanded into `cell`, driven as RunTrackedEpisode
// drives a lattice step (slots from where they stand, parking headings, StepGoal every control
// step); returns the simulated time until every one is inside the cell's arrival square.
double DriveIntoOneCell(Fleet& fleet, const Arena& arena, int side,
                        const std::vector<Vec2i>& starts, Vec2i cell, double limit_s) {
  for (const Vec2i s : starts) {
    const Vec2d p = arena.CellCentre(side, s);
    fleet.Add({p.x, p.y, kPi / 2});
  }
  const int n = static_cast<int>(starts.size());
  for (int k = 0; k < n; ++k) {
    fleet.peers[k].goal_cell = cell;
    fleet.peers[k].has_goal = true;
    fleet.peers[k].from = {fleet.peers[k].pose.x, fleet.peers[k].pose.y};
    fleet.peers[k].has_from = true;
  }
  std::vector<Vec2d> slots(n);
  for (int k = 0; k < n; ++k) {
    slots[k] = SlotGoal(arena, side, k, cell, fleet.peers);
    fleet.vehicles[k]->SetGoal(slots[k]);
    fleet.vehicles[k]->SetParkHeading(SlotHeading(arena, side, cell, slots[k]));
  }
  const auto all_in = [&] {
    for (const auto& v : fleet.vehicles) {
      if (!arena.Arrived(side, {v->pose().x, v->pose().y}, cell)) return false;
    }
    return true;
  };
  const double dt = arena.vehicle.control_period_s;
  double t = 0.0;
  while (!all_in() && t < limit_s) {
    for (int k = 0; k < n; ++k) fleet.peers[k].pose = fleet.vehicles[k]->pose();
    for (int k = 0; k < n; ++k) {
      fleet.vehicles[k]->SetGoal(
          StepGoal(arena, side, cell, slots[k], fleet.peers[k].pose, k, fleet.peers, t));
    }
    t += fleet.Run(dt / 2, [] { return false; });  // one control step
  }
  return t;
}

TEST(SharedCell, ThreeRobotsSentIntoOneCellFromDifferentSidesAllArriveSafely) {
  const Arena arena = LoadArenaFile(kPreset);
  const std::vector<std::vector<Vec2i>> cases = {
      {{4, 5}, {6, 5}, {5, 4}},  // left, right, below
      {{4, 4}, {6, 6}, {5, 6}},  // two diagonals and above
      {{5, 5}, {4, 5}, {6, 5}},  // one already there, one each side
      {{5, 4}, {5, 6}, {4, 6}},
  };
  for (const auto& starts : cases) {
    Fleet fleet(arena);
    const double t = DriveIntoOneCell(fleet, arena, 10, starts, {5, 5}, 30.0);
    EXPECT_LT(t, 30.0) << "from " << starts[0].x << "," << starts[0].y;
    EXPECT_GT(t, 0.5);  // they did drive
    fleet.ExpectValid();
  }
}

TEST(SharedCell, FourRobotsSentIntoOneCellFromDifferentSidesAllArriveSafely) {
  const Arena arena = LoadArenaFile(kPreset);
  const std::vector<std::vector<Vec2i>> cases = {
      {{4, 5}, {6, 5}, {5, 4}, {5, 6}},  // the four sides
      {{4, 4}, {6, 6}, {4, 6}, {6, 4}},  // the four diagonals
      {{5, 5}, {4, 5}, {6, 6}, {5, 4}},  // one already there
      {{4, 5}, {4, 6}, {6, 5}, {6, 4}},  // two from the left, two from the right
  };
  for (const auto& starts : cases) {
    Fleet fleet(arena);
    const double t = DriveIntoOneCell(fleet, arena, 10, starts, {5, 5}, 30.0);
    EXPECT_LT(t, 30.0) << "from " << starts[0].x << "," << starts[0].y << " and " << starts[1].x
                       << "," << starts[1].y;
    EXPECT_GT(t, 0.5);  // they did drive
    fleet.ExpectValid();
  }
}

TEST(SlotGoal, IsTheCentreForOneAndOppositeCornersForTwo) {
  const Arena arena = LoadArenaFile(kPreset);
  const Vec2d c = arena.CellCentre(10, {5, 5});
  std::vector<PeerPose> peers = {
      {0, {}, {5, 5}, true}, {1, {}, {5, 5}, true}, {2, {}, {7, 7}, true}};
  std::vector<PeerPose> alone = {{0, {}, {5, 5}, true}, {2, {}, {7, 7}, true}};
  EXPECT_EQ(SlotGoal(arena, 10, 0, {5, 5}, alone), c);
  const Vec2d s0 = SlotGoal(arena, 10, 0, {5, 5}, peers);
  const Vec2d s1 = SlotGoal(arena, 10, 1, {5, 5}, peers);
  EXPECT_NEAR(std::abs(s0.x - c.x), arena.SlotOffset(), 1e-12);
  EXPECT_NEAR(s0.x + s1.x, 2 * c.x, 1e-12);  // opposite corners
  EXPECT_NEAR(s0.y + s1.y, 2 * c.y, 1e-12);
  EXPECT_TRUE(arena.Arrived(10, s0, {5, 5}));
  // Both robots compute the same pair, whatever the order they hear the others in.
  std::vector<PeerPose> reversed(peers.rbegin(), peers.rend());
  EXPECT_EQ(SlotGoal(arena, 10, 1, {5, 5}, reversed), s1);
}

TEST(SlotGoal, StaysAwayFromTheWalls) {
  const Arena arena = LoadArenaFile(kPreset);
  std::vector<PeerPose> peers = {{0, {}, {5, 11}, true}, {1, {}, {5, 11}, true}};
  for (int id = 0; id < 2; ++id) {
    const Vec2d s = SlotGoal(arena, 10, id, {5, 11}, peers);
    EXPECT_LE(s.y, arena.y_max - arena.WallClearance());
    EXPECT_TRUE(arena.Arrived(10, s, {5, 11}));
  }
}

// The counters count what the Robotarium simulator's _validate counts: steps with a centre
// outside, pairs of check points at most 0.135 m apart, steps with a wheel over its limit.
TEST(ValidityMonitor, CountsAsTheRobotariumCounts) {
  const Arena arena;
  ValidityMonitor m(arena);
  // Robot 2's body crosses x_max = 1.6 but its centre is inside; robot 3's centre is outside.
  const std::vector<Pose2> poses = {{0, 0, 0}, {0.15, 0, 0}, {1.58, 0, 0}, {1.0, 1.01, 0}};
  // Robot 1: v = 0.25 (both wheels at 15.6 rad/s); robot 2: omega = -4 alone (a wheel at
  // 0.22 m/s); robot 3: v = 0.1 with omega = 3.6 (the case the old |v|, |omega| check passed:
  // a wheel at 0.298 m/s).
  const std::vector<VelocityCommand> commands = {{0.1, 0}, {0.25, 0}, {0, -4}, {0.1, 3.6}};
  m.Check(poses, commands);
  EXPECT_EQ(m.validity().collisions, 0);  // check points 0.15 apart
  EXPECT_EQ(m.validity().boundary_violations, 1);     // one step with a centre outside
  EXPECT_EQ(m.validity().body_outside_violations, 2);  // robots 2 and 3
  EXPECT_EQ(m.validity().actuator_violations, 1);     // one step with a wheel over
  EXPECT_NEAR(m.validity().min_separation_m, 0.15, 1e-12);
  // Within the limits: both wheels at most 0.2 m/s, the centre on the wall itself.
  const std::vector<Pose2> inside = {{0, 0, 0}, {1.6, 0.5, 0}};
  m.Check(inside, std::vector<VelocityCommand>{{0.2, 0}, {0.09, 2.0}});
  EXPECT_EQ(m.validity().boundary_violations, 1);
  EXPECT_EQ(m.validity().actuator_violations, 1);
  const std::vector<Pose2> facing = {{0, 0, 0}, {0.15, 0, kPi}};  // check points 0.1 apart
  m.Check(facing, commands);
  EXPECT_EQ(m.validity().collisions, 1);
  // Exactly at the collision diameter counts (the Robotarium's <=).
  const std::vector<Pose2> touching = {{0, 0, 0}, {0.135, 0, 0}};
  m.Check(touching, {});
  EXPECT_EQ(m.validity().collisions, 2);
  EXPECT_EQ(m.validity().steps, 4);
}

TEST(MakeVehicle, TheLatticeVehicleJumpsAtTheFirstTick) {
  const Arena arena;
  auto v = MakeVehicle(VehicleKind::kLattice, arena, 0);
  v->Reset({0, 0, 0});
  v->SetGoal({0.5, 0.25});
  EXPECT_FALSE(v->Arrived());
  v->Tick({});
  EXPECT_TRUE(v->Arrived());
  EXPECT_EQ(v->pose().x, 0.5);
}

TEST(VehicleKind, NamesParseBackAndAnUnknownKindIsOneLine) {
  for (const VehicleKind k : {VehicleKind::kLattice, VehicleKind::kUnicycle}) {
    EXPECT_EQ(ParseVehicleKind(VehicleKindName(k)), k);
  }
  EXPECT_EQ(MakeVehicle(VehicleKind::kUnicycle, Arena{}, 0)->name(), "unicycle");
  try {
    ParseVehicleKind("hovercraft");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "unknown --vehicle 'hovercraft' (expected lattice or unicycle)");
  }
}

}  // namespace
}  // namespace firefleet::core::robots
