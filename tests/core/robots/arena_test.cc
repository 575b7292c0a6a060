#include "runtime/core/robots/arena.h"

#include <string>

#include <gtest/gtest.h>

#include "runtime/core/check.h"

namespace firefleet::core::robots {
namespace {

const char* const kPreset = FIREFLEET_SOURCE_ROOT "/deploy/arenas/robotarium.ini";

// The message of the firefleet::Error that `fn` throws ("" if none).
template <typename Fn>
std::string ErrorOf(Fn fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ArenaFile, ThePresetLoadsAsTheRobotarium) {
  const Arena a = LoadArenaFile(kPreset);
  EXPECT_EQ(a.x_min, -1.6);
  EXPECT_EQ(a.y_max, 1.0);
  EXPECT_DOUBLE_EQ(a.cell_size_m, 1.0 / 6.0);
  EXPECT_EQ(a.vehicle.diameter_m, 0.11);
  EXPECT_EQ(a.vehicle.max_linear_mps, 0.2);
  EXPECT_EQ(a.vehicle.control_period_s, 0.033);
  EXPECT_EQ(a.vehicle.wheel_radius_m, 0.016);
  EXPECT_EQ(a.vehicle.base_length_m, 0.11);
  EXPECT_DOUBLE_EQ(a.vehicle.MaxWheelSpeed(), 12.5);  // the Robotarium's 0.2 / 0.016 rad/s
  EXPECT_EQ(a.safety.collision_diameter_m, 0.135);
  EXPECT_EQ(a.safety.collision_offset_m, 0.025);
  EXPECT_EQ(a.safety.safety_distance_m, 0.14);
  EXPECT_NO_THROW(a.Validate(10));
  EXPECT_EQ(a, Arena{});  // the built-in defaults are the preset
}

TEST(ArenaFile, RoundTripsThroughArenaToIni) {
  const Arena a = LoadArenaFile(kPreset);
  EXPECT_EQ(ParseArena(ArenaToIni(a), "round trip"), a);
  Arena b = a;
  b.centred = false;
  b.origin_x = -0.9;
  b.origin_y = -0.95;
  b.rotation_rad = 0.1;
  b.safety.barrier_gain = 7.5;
  const Arena back = ParseArena(ArenaToIni(b), "round trip");
  EXPECT_NEAR(back.rotation_rad, b.rotation_rad, 1e-15);
  Arena same_angle = back;
  same_angle.rotation_rad = b.rotation_rad;
  EXPECT_EQ(same_angle, b);
  EXPECT_EQ(ArenaToIni(back), ArenaToIni(ParseArena(ArenaToIni(back), "again")));
}

struct BadFile {
  const char* what;
  const char* text;
  const char* must_name;  // the key (or words) the one-line error must contain
};

TEST(ArenaFile, EveryErrorIsOneLineNamingTheFileAndTheKey) {
  const BadFile cases[] = {
      {"unknown key", "[arena]\nx_mn = 1\n", "arena.x_mn"},
      {"unknown section", "[wheels]\nradius = 1\n", "wheels.radius"},
      {"bad number", "[vehicle]\nmax_linear = fast\n", "vehicle.max_linear"},
      {"bad bool", "[lattice]\ncentred = maybe\n", "lattice.centred"},
      {"negative limit", "[vehicle]\nmax_angular = -3.6\n", "vehicle.max_angular"},
      {"zero limit", "[vehicle]\nmax_linear = 0\n", "vehicle.max_linear"},
      {"zero period", "[vehicle]\ncontrol_period = 0\n", "vehicle.control_period"},
      {"zero wheel", "[vehicle]\nwheel_radius = 0\n", "vehicle.wheel_radius"},
      {"bad wheel", "[vehicle]\nwheel_radius = small\n", "vehicle.wheel_radius"},
      {"negative base", "[vehicle]\nbase_length = -0.11\n", "vehicle.base_length"},
      {"base wider than the body", "[vehicle]\nbase_length = 0.2\n", "vehicle.base_length"},
      {"zero cell", "[lattice]\ncell_size = 0\n", "lattice.cell_size"},
      {"negative offset", "[safety]\ncollision_offset = -0.01\n", "safety.collision_offset"},
      {"zero gain", "[safety]\nbarrier_gain = 0\n", "safety.barrier_gain"},
      {"zero timeout", "[arrival]\ntimeout = 0\n", "arrival.timeout"},
      {"huge margin", "[arrival]\nmargin = 0.1\n", "arrival.margin"},
      {"empty bounds", "[arena]\nx_min = 1\nx_max = 1\n", "arena.x_max"},
      {"safety below collision", "[safety]\nsafety_distance = 0.13\n", "safety.collision_diameter"},
      {"safety too large for the cell", "[safety]\nsafety_distance = 0.15\n",
       "too large for lattice.cell_size"},
      {"duplicate key", "[arena]\nx_min = -1\nx_min = -2\n", "arena.x_min"},
  };
  for (const BadFile& c : cases) {
    const std::string e = ErrorOf([&] { ParseArena(c.text, "bad.ini"); });
    EXPECT_NE(e.find("bad.ini: "), std::string::npos) << c.what << ": " << e;
    EXPECT_NE(e.find(c.must_name), std::string::npos) << c.what << ": " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << c.what << ": " << e;
  }
}

TEST(ArenaFile, AMissingFileIsNamed) {
  const std::string e = ErrorOf([] { LoadArenaFile("/nonexistent/arena.ini"); });
  EXPECT_NE(e.find("/nonexistent/arena.ini"), std::string::npos) << e;
}

TEST(Arena, AForestThatDoesNotFitTheBoundsIsRejected) {
  const Arena a = LoadArenaFile(kPreset);
  EXPECT_NO_THROW(a.Validate(10));  // 12 cells of 1/6 m = 2 m exactly
  const std::string e = ErrorOf([&] { a.Validate(11); });
  EXPECT_NE(e.find("side 11"), std::string::npos) << e;
  EXPECT_NE(e.find("arena.y_min"), std::string::npos) << e;
  Arena big_cells = a;
  big_cells.cell_size_m = 0.2;  // 2.4 m
  EXPECT_NE(ErrorOf([&] { big_cells.Validate(10); }).find("lattice.cell_size 0.2"),
            std::string::npos);
}

TEST(Arena, CellCentreAndCellOfAreInverse) {
  Arena a = LoadArenaFile(kPreset);
  for (const double rotation : {0.0, 0.3}) {
    a.rotation_rad = rotation;
    for (int x = 0; x <= 11; ++x) {
      for (int y = 0; y <= 11; ++y) {
        const Vec2d p = a.CellCentre(10, {x, y});
        EXPECT_EQ(a.CellOf(10, p), (Vec2i{x, y}));
        EXPECT_TRUE(a.Arrived(10, p, {x, y}));
        EXPECT_FALSE(a.Arrived(10, p, {x + 1, y}));
      }
    }
  }
}

TEST(Arena, TheCentredFrameSpansTheHeightAndEveryCellOfItIsInside) {
  const Arena a = LoadArenaFile(kPreset);
  EXPECT_NEAR(a.CellCentre(10, {0, 0}).y - a.cell_size_m / 2, -1.0, 1e-12);
  EXPECT_NEAR(a.CellCentre(10, {11, 11}).y + a.cell_size_m / 2, 1.0, 1e-12);
  EXPECT_NEAR(a.CellCentre(10, {0, 0}).x + a.CellCentre(10, {11, 0}).x, 0.0, 1e-12);
  for (int x = 0; x <= 11; ++x) {
    for (int y = 0; y <= 11; ++y) EXPECT_TRUE(a.CellInside(10, {x, y}));
  }
  EXPECT_FALSE(a.CellInside(10, {5, 12}));
  EXPECT_FALSE(a.CellInside(10, {5, -1}));
  EXPECT_TRUE(a.CellInside(10, {-1, 5}));  // the floor is wider than the frame
}

TEST(Arena, ArrivalIsTheCellSquareShrunkByTheMargin) {
  const Arena a = LoadArenaFile(kPreset);
  const Vec2d c = a.CellCentre(10, {5, 5});
  const double half = a.cell_size_m / 2 - a.arrival_margin_m;
  EXPECT_TRUE(a.Arrived(10, {c.x + half - 1e-9, c.y - half + 1e-9}, {5, 5}));
  EXPECT_FALSE(a.Arrived(10, {c.x + half + 1e-6, c.y}, {5, 5}));
}

}  // namespace
}  // namespace firefleet::core::robots
