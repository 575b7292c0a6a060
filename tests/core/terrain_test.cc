// Terrain files (runtime/core/terrain.h): PGM P2 / P5 and CSV, scales, one clear error per bad
// file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>

#include "runtime/core/check.h"
#include "runtime/core/terrain.h"
#include "runtime/core/world.h"

namespace firefleet::core {
namespace {

// Expects ParseTerrain(contents, name, scale) to throw an Error whose message holds `fragment`.
void ExpectError(const std::string& contents, const std::string& name, const std::string& fragment,
                 const TerrainScale& scale = {}) {
  try {
    ParseTerrain(contents, name, scale);
    ADD_FAILURE() << name << ": accepted, expected an error with '" << fragment << "'";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
    EXPECT_NE(what.find(name), std::string::npos) << "the message names the file: " << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
  }
}

TEST(Terrain, PlainPgmScalesGreyLevelsAndReadsTheScaleComment) {
  const Terrain t = ParseTerrain(
      "P2\n# metres_per_cell 30 metres_per_level 0.5\n3 2\n255\n0 10 20\n30 40 255\n", "a.pgm");
  EXPECT_EQ(t.height(), 2);
  EXPECT_EQ(t.width(), 3);
  EXPECT_EQ(t.cell_size_m(), 30.0);
  EXPECT_EQ(t.Elevation(0, 1), 5.0);  // first file row = lattice row 0
  EXPECT_EQ(t.Elevation(1, 2), 127.5);
  EXPECT_FALSE(t.Flat());
}

TEST(Terrain, CallerScaleWinsOverTheFileAndDefaultsApply) {
  TerrainScale scale;
  scale.metres_per_cell = 5.0;
  const Terrain t = ParseTerrain("P2 2 1 # metres_per_cell 30\n9\n1 9\n", "b.pgm", scale);
  EXPECT_EQ(t.cell_size_m(), 5.0);
  EXPECT_EQ(t.Elevation(0, 1), 9.0 * kDefaultMetresPerLevel);
  EXPECT_EQ(ParseTerrain("P2 1 1 9 0", "c.pgm").cell_size_m(), kDefaultMetresPerCell);
}

TEST(Terrain, RawPgmEightAndSixteenBit) {
  std::string eight = "P5\n2 2\n255\n";
  eight += std::string{'\x00', '\x01', '\x7f', '\xff'};
  const Terrain t8 = ParseTerrain(eight, "e.pgm");
  EXPECT_EQ(t8.Elevation(1, 0), 127.0);
  EXPECT_EQ(t8.Elevation(1, 1), 255.0);
  std::string sixteen = "P5 2 1 1000\n";
  sixteen += std::string{'\x03', '\xe8', '\x01', '\x00'};  // 1000, 256 big-endian
  const Terrain t16 = ParseTerrain(sixteen, "s.pgm");
  EXPECT_EQ(t16.Elevation(0, 0), 1000.0);
  EXPECT_EQ(t16.Elevation(0, 1), 256.0);
}

TEST(Terrain, CsvHoldsMetresRowByRow) {
  const Terrain t = ParseTerrain("# metres_per_cell 20\n1.5, 2,3\n\n-4,5e1,6\n", "d.csv");
  EXPECT_EQ(t.height(), 2);
  EXPECT_EQ(t.width(), 3);
  EXPECT_EQ(t.cell_size_m(), 20.0);
  EXPECT_EQ(t.Elevation(0, 0), 1.5);
  EXPECT_EQ(t.Elevation(1, 0), -4.0);  // below the datum is fine
  EXPECT_EQ(t.Elevation(1, 1), 50.0);
}

TEST(Terrain, SlopeIsTheAngleFromTheBurningCellUp) {
  const Terrain t(1, 2, {0.0, 10.0}, 10.0, "s");
  EXPECT_NEAR(t.SlopeDeg(0, 0, 0, 1), 45.0, 1e-12);
  EXPECT_NEAR(t.SlopeDeg(0, 1, 0, 0), -45.0, 1e-12);
  EXPECT_NEAR(t.SlopeFactor(0, 0, 0, 1), std::exp(0.078 * 45.0), 1e-9);
}

TEST(Terrain, EveryBadFileGivesItsOwnError) {
  ExpectError("P3 1 1 255 0", "m.pgm", "expected magic P2 or P5");
  ExpectError("", "m.pgm", "expected magic P2 or P5");
  ExpectError("P2 3", "h.pgm", "missing height");
  ExpectError("P2 3 x 255", "h.pgm", "height must be a non-negative integer");
  ExpectError("P2 0 3 255", "z.pgm", "size 0 x 3");
  ExpectError("P2 1 1 0 0", "v.pgm", "maxval must be in [1, 65535]");
  ExpectError("P2 1 1 70000 0", "v.pgm", "maxval must be in [1, 65535]");
  ExpectError("P2 2 1 255 1 a", "n.pgm", "non-numeric grey level 'a' at row 0, col 1");
  ExpectError("P2 2 1 255 1", "f.pgm", "P2 raster has 1 values, expected 2");
  ExpectError("P2 2 1 255 1 2 3", "f.pgm", "more than 2 values");
  ExpectError("P2 2 1 9 1 10", "g.pgm", "grey level 10 above maxval 9");
  ExpectError("P5 2 2 255\n\x01\x02", "r.pgm", "P5 raster has 2 bytes, expected 4");
  ExpectError("P5 1 1 255\n\x01\x02", "r.pgm", "1 bytes of trailing data");
  ExpectError("P2 # metres_per_cell -3\n1 1 255 0", "k.pgm", "metres_per_cell must be > 0");
  ExpectError("P2 # metres_per_level x\n1 1 255 0", "k.pgm", "must be followed by a number");
  ExpectError("1,2\n3\n", "r.csv", "line 2 has 1 values, the rows above have 2");
  ExpectError("1,2\n3,abc\n", "n.csv", "line 2, field 2: 'abc' is not a finite number");
  ExpectError("1,nan\n", "n.csv", "'nan' is not a finite number");
  ExpectError("1,,2\n", "n.csv", "field 2: '' is not a finite number");
  ExpectError("# nothing\n", "e.csv", "no rows of values");
  ExpectError("1,2\n", "u.txt", "unknown format");
  TerrainScale negative;
  negative.metres_per_cell = -10.0;
  ExpectError("1,2\n", "s.csv", "metres_per_cell must be > 0, got -10", negative);
  TerrainScale zero_level;
  zero_level.metres_per_level = 0.0;
  ExpectError("P2 1 1 255 0", "s.pgm", "metres_per_level must be > 0", zero_level);
  TerrainScale level_for_csv;
  level_for_csv.metres_per_level = 2.0;
  ExpectError("1,2\n", "s.csv", "metres_per_level applies to PGM files only", level_for_csv);
}

TEST(Terrain, MissingFileAndWrongSizeAreErrors) {
  EXPECT_THROW(LoadTerrain("/nonexistent/terrain.pgm"), Error);
  const std::string path = ::testing::TempDir() + "firefleet_terrain_test.csv";
  {
    std::ofstream out(path);
    out << "0,1,2\n3,4,5\n";
  }
  const Terrain t = LoadTerrain(path);
  EXPECT_EQ(t.source(), path);
  WorldConfig config;
  config.agents = 0;
  config.forest.terrain = std::make_shared<const Terrain>(t);
  try {
    World world(config, 1);
    ADD_FAILURE() << "a 2 x 3 terrain under a 50 x 50 forest was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path + " is 2 x 3 cells, the forest is 50 x 50"),
              std::string::npos)
        << e.what();
  }
  std::remove(path.c_str());
}

TEST(FuelMap, CsvOfBetaValuesAndItsErrors) {
  const FuelMap m = ParseFuelMap("# fuel\n0.9,1\n0,0.5\n", "f.csv");
  EXPECT_EQ(m.height, 2);
  EXPECT_EQ(m.width, 2);
  EXPECT_EQ(m.beta[1], 1.0);
  EXPECT_EQ(m.beta[2], 0.0);
  auto expect_error = [](const std::string& contents, const std::string& name,
                         const std::string& fragment) {
    try {
      ParseFuelMap(contents, name);
      ADD_FAILURE() << name << ": accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_error("0.5,1.5\n", "b.csv", "beta of cell (0, 1) must be in [0, 1], got 1.5");
  expect_error("0.5,-0.1\n", "b.csv", "must be in [0, 1]");
  expect_error("0.5,x\n", "b.csv", "fuel map b.csv: line 1, field 2: 'x' is not a finite number");
  expect_error("0.5\n0.5,0.5\n", "b.csv", "line 2 has 2 values");
  expect_error("0.5\n", "b.pgm", "expected a .csv file");
  EXPECT_THROW(LoadFuelMap("/nonexistent/fuel.csv"), Error);
  WorldConfig config;
  config.agents = 0;
  config.forest.fuel = std::make_shared<const FuelMap>(m);
  EXPECT_THROW(config.Validate(), Error);
}

// The shipped example terrains load and fit the default forest.
TEST(Terrain, ShippedExamplesLoad) {
  for (const char* name : {"ridge.pgm", "hill_valley.csv"}) {
    const Terrain t = LoadTerrain(std::string(FIREFLEET_SOURCE_ROOT) + "/deploy/terrains/" + name);
    EXPECT_EQ(t.height(), 50) << name;
    EXPECT_EQ(t.width(), 50) << name;
    EXPECT_FALSE(t.Flat()) << name;
  }
}

}  // namespace
}  // namespace firefleet::core
