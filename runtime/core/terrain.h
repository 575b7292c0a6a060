// Terrain under the forest: an elevation per lattice cell (metres) and the cell size, read from a
// plain file. The fire model turns it into the slope factor of Alexandridis et al. 2008
// (docs/design.md "Wind, terrain and several ignitions").
//
// File formats (the first row of the file is lattice row 0, the top of the pictures, highest y):
//   *.pgm  Netpbm grey map, plain (P2, ASCII) or raw (P5, 8 or 16 bit big-endian);
//          elevation = grey level * metres_per_level.
//   *.csv  one lattice row per line, comma-separated elevations in metres.
// Either may carry its scale in comment lines (`#` to the end of the line; in a PGM only in the
// header), as `key value` words anywhere in the comment:
//   # metres_per_cell 30 metres_per_level 0.5
// TerrainScale values given by the caller win over the file's; the defaults are 10 m per cell and
// 1 m per grey level.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace firefleet::core {

// Slope coefficient a of the slope factor p_s = exp(a * theta_s), per degree (Alexandridis 2008).
inline constexpr double kSlopeCoefficientPerDeg = 0.078;

inline constexpr double kDefaultMetresPerCell = 10.0;
inline constexpr double kDefaultMetresPerLevel = 1.0;

// How a terrain file is scaled; unset = the file's comment, else the default above.
struct TerrainScale {
  std::optional<double> metres_per_cell;   // side of one lattice cell (the slope's run), > 0
  std::optional<double> metres_per_level;  // PGM only: metres per grey level, > 0
};

class Terrain {
 public:
  // `elevation_m` is row-major, height * width entries, finite; cell_size_m > 0. `source` names
  // the terrain in error messages (a file name). Throws firefleet::Error otherwise.
  Terrain(int height, int width, std::vector<double> elevation_m, double cell_size_m,
          std::string source = "terrain");

  int height() const { return height_; }
  int width() const { return width_; }
  double cell_size_m() const { return cell_size_m_; }
  const std::string& source() const { return source_; }
  // Elevation of (row, col) in metres; (row, col) inside.
  double Elevation(int row, int col) const { return elevation_m_[row * width_ + col]; }
  // Row-major elevations, height * width entries.
  const std::vector<double>& elevations() const { return elevation_m_; }

  // Slope angle in degrees from cell (from_row, from_col) up to the neighbouring cell
  // (to_row, to_col): atan((elev_to - elev_from) / cell_size) (negative downhill).
  double SlopeDeg(int from_row, int from_col, int to_row, int to_col) const;
  // p_s = exp(kSlopeCoefficientPerDeg * SlopeDeg(...)): 1 on flat ground, > 1 uphill.
  double SlopeFactor(int from_row, int from_col, int to_row, int to_col) const;
  // True when every cell has the same elevation (every slope factor is exactly 1).
  bool Flat() const;

 private:
  int height_;
  int width_;
  std::vector<double> elevation_m_;
  double cell_size_m_;
  std::string source_;
};

// Reads a terrain file (format by extension, .pgm or .csv). Throws firefleet::Error with one line
// naming the file and what is wrong: missing, unknown extension, bad header, non-numeric or
// non-finite value, ragged rows, short or long raster, value above maxval, bad scale.
Terrain LoadTerrain(const std::string& path, const TerrainScale& scale = {});
// The same from the file's contents; `name` stands for the file in messages and decides the
// format by its extension.
Terrain ParseTerrain(std::string_view contents, const std::string& name,
                     const TerrainScale& scale = {});

// A per-cell beta (fuel): the probability that a burning tree of that cell keeps burning in one
// update without retardant, replacing ForestParams::beta cell by cell (with retardant:
// max(0, beta - delta_beta)). File: CSV laid out as a terrain CSV (first line = lattice row 0),
// values in [0, 1].
struct FuelMap {
  int height = 0;
  int width = 0;
  std::vector<double> beta;  // row-major, height * width
  std::string source;        // names the map in messages
};

// Reads a fuel map (.csv). Throws firefleet::Error with one line naming the file: missing,
// not .csv, non-numeric, ragged, or a value outside [0, 1].
FuelMap LoadFuelMap(const std::string& path);
FuelMap ParseFuelMap(std::string_view contents, const std::string& name);

}  // namespace firefleet::core
