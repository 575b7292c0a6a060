#include "runtime/core/terrain.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <numbers>
#include <sstream>

#include "runtime/core/check.h"

namespace firefleet::core {

Terrain::Terrain(int height, int width, std::vector<double> elevation_m, double cell_size_m,
                 std::string source)
    : height_(height),
      width_(width),
      elevation_m_(std::move(elevation_m)),
      cell_size_m_(cell_size_m),
      source_(std::move(source)) {
  FIREFLEET_THROW_UNLESS(height_ > 0 && width_ > 0, "terrain ", source_,
                         ": size must be positive, got ", height_, " x ", width_);
  FIREFLEET_THROW_UNLESS(static_cast<long long>(height_) * width_ ==
                             static_cast<long long>(elevation_m_.size()),
                         "terrain ", source_, ": ", elevation_m_.size(), " elevations for ",
                         height_, " x ", width_, " cells");
  FIREFLEET_THROW_UNLESS(std::isfinite(cell_size_m_) && cell_size_m_ > 0.0, "terrain ", source_,
                         ": metres_per_cell must be > 0, got ", cell_size_m_);
  for (size_t i = 0; i < elevation_m_.size(); ++i) {
    FIREFLEET_THROW_UNLESS(std::isfinite(elevation_m_[i]), "terrain ", source_,
                           ": elevation of cell (", i / width_, ", ", i % width_,
                           ") is not finite");
  }
}

double Terrain::SlopeDeg(int from_row, int from_col, int to_row, int to_col) const {
  const double rise = Elevation(to_row, to_col) - Elevation(from_row, from_col);
  return std::atan(rise / cell_size_m_) * (180.0 / std::numbers::pi);
}

double Terrain::SlopeFactor(int from_row, int from_col, int to_row, int to_col) const {
  return std::exp(kSlopeCoefficientPerDeg * SlopeDeg(from_row, from_col, to_row, to_col));
}

bool Terrain::Flat() const {
  for (const double e : elevation_m_) {
    if (e != elevation_m_.front()) return false;
  }
  return true;
}

namespace {

bool EndsWith(const std::string& s, std::string_view tail) {
  if (s.size() < tail.size()) return false;
  for (size_t i = 0; i < tail.size(); ++i) {
    const char a = s[s.size() - tail.size() + i];
    if (std::tolower(static_cast<unsigned char>(a)) != tail[i]) return false;
  }
  return true;
}

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsSpace(s.back())) s.remove_suffix(1);
  return s;
}

// A whole token as a finite double, or nullopt.
std::optional<double> ParseDouble(std::string_view token) {
  double v = 0.0;
  if (token.empty()) return std::nullopt;
  if (token.front() == '+') token.remove_prefix(1);
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (ec != std::errc() || end != token.data() + token.size() || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

// A whole token as a non-negative integer, or nullopt.
std::optional<long long> ParseCount(std::string_view token) {
  long long v = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (token.empty() || ec != std::errc() || end != token.data() + token.size() || v < 0) {
    return std::nullopt;
  }
  return v;
}

// Scale words found in comments: `metres_per_cell X`, `metres_per_level X`.
struct ScaleWords {
  std::optional<double> metres_per_cell;
  std::optional<double> metres_per_level;
};

void ReadScaleWords(std::string_view comment, const std::string& name, ScaleWords& out) {
  std::istringstream words{std::string(comment)};
  std::string word;
  while (words >> word) {
    std::optional<double>* slot = word == "metres_per_cell"    ? &out.metres_per_cell
                                  : word == "metres_per_level" ? &out.metres_per_level
                                                               : nullptr;
    if (slot == nullptr) continue;
    std::string value;
    words >> value;
    const std::optional<double> v = ParseDouble(value);
    FIREFLEET_THROW_UNLESS(v.has_value(), "terrain ", name, ": ", word,
                           " in a comment must be followed by a number, got '", value, "'");
    *slot = v;
  }
}

// The scale in effect: the caller's, else the file's, else the default; each must be > 0.
double ScaleValue(const std::optional<double>& given, const std::optional<double>& in_file,
                  double fallback, const char* key, const std::string& name) {
  const double v = given ? *given : in_file ? *in_file : fallback;
  FIREFLEET_THROW_UNLESS(std::isfinite(v) && v > 0.0, "terrain ", name, ": ", key,
                         " must be > 0, got ", v);
  return v;
}

// Netpbm header reader: tokens separated by whitespace, `#` comments to the end of the line.
class PgmHeader {
 public:
  PgmHeader(std::string_view data, const std::string& name) : data_(data), name_(name) {}

  long long Next(const char* what) {
    SkipSpaceAndComments();
    const size_t start = pos_;
    while (pos_ < data_.size() && !IsSpace(data_[pos_]) && data_[pos_] != '#') ++pos_;
    const std::string_view token = data_.substr(start, pos_ - start);
    FIREFLEET_THROW_UNLESS(!token.empty(), "terrain ", name_, ": bad PGM header: missing ", what);
    const std::optional<long long> v = ParseCount(token);
    FIREFLEET_THROW_UNLESS(v.has_value(), "terrain ", name_, ": bad PGM header: ", what,
                           " must be a non-negative integer, got '", token, "'");
    return *v;
  }
  size_t pos() const { return pos_; }
  const ScaleWords& scale() const { return scale_; }

 private:
  void SkipSpaceAndComments() {
    while (pos_ < data_.size()) {
      if (IsSpace(data_[pos_])) {
        ++pos_;
      } else if (data_[pos_] == '#') {
        const size_t end = std::min(data_.find('\n', pos_), data_.size());
        ReadScaleWords(data_.substr(pos_ + 1, end - pos_ - 1), name_, scale_);
        pos_ = end;
      } else {
        return;
      }
    }
  }

  std::string_view data_;
  const std::string& name_;
  size_t pos_ = 2;  // after the magic
  ScaleWords scale_;
};

Terrain ParsePgm(std::string_view data, const std::string& name, const TerrainScale& scale) {
  FIREFLEET_THROW_UNLESS(data.size() >= 2 && data[0] == 'P' && (data[1] == '2' || data[1] == '5'),
                         "terrain ", name, ": bad PGM header: expected magic P2 or P5");
  const bool binary = data[1] == '5';
  PgmHeader header(data, name);
  const long long width = header.Next("width");
  const long long height = header.Next("height");
  const long long maxval = header.Next("maxval");
  FIREFLEET_THROW_UNLESS(width >= 1 && height >= 1 && width * height <= 4'000'000, "terrain ",
                         name, ": bad PGM header: size ", width, " x ", height,
                         " (each side >= 1, at most 4e6 cells)");
  FIREFLEET_THROW_UNLESS(maxval >= 1 && maxval <= 65535, "terrain ", name,
                         ": bad PGM header: maxval must be in [1, 65535], got ", maxval);
  const double per_level = ScaleValue(scale.metres_per_level, header.scale().metres_per_level,
                                      kDefaultMetresPerLevel, "metres_per_level", name);
  const double per_cell = ScaleValue(scale.metres_per_cell, header.scale().metres_per_cell,
                                     kDefaultMetresPerCell, "metres_per_cell", name);
  const long long cells = width * height;
  std::vector<double> elevation(static_cast<size_t>(cells));
  size_t pos = header.pos();
  auto check_level = [&](long long level, long long k) {
    FIREFLEET_THROW_UNLESS(level <= maxval, "terrain ", name, ": grey level ", level,
                           " above maxval ", maxval, " at row ", k / width, ", col ", k % width);
    elevation[k] = static_cast<double>(level) * per_level;
  };
  if (binary) {
    FIREFLEET_THROW_UNLESS(pos < data.size() && IsSpace(data[pos]), "terrain ", name,
                           ": bad PGM header: no whitespace after maxval");
    ++pos;
    const long long bytes_per = maxval < 256 ? 1 : 2;
    const long long expected = cells * bytes_per;
    const long long got = static_cast<long long>(data.size() - pos);
    FIREFLEET_THROW_UNLESS(got >= expected, "terrain ", name, ": P5 raster has ", got,
                           " bytes, expected ", expected, " (", width, " x ", height, ")");
    FIREFLEET_THROW_UNLESS(got == expected, "terrain ", name, ": ", got - expected,
                           " bytes of trailing data after the P5 raster");
    const auto* raster = reinterpret_cast<const unsigned char*>(data.data() + pos);
    for (long long k = 0; k < cells; ++k) {
      const long long level =
          bytes_per == 1 ? raster[k] : (static_cast<long long>(raster[2 * k]) << 8) | raster[2 * k + 1];
      check_level(level, k);
    }
  } else {
    long long k = 0;
    while (true) {
      while (pos < data.size() && IsSpace(data[pos])) ++pos;
      if (pos >= data.size()) break;
      const size_t start = pos;
      while (pos < data.size() && !IsSpace(data[pos])) ++pos;
      const std::string_view token = data.substr(start, pos - start);
      FIREFLEET_THROW_UNLESS(k < cells, "terrain ", name, ": P2 raster has more than ", cells,
                             " values (", width, " x ", height, ")");
      const std::optional<long long> level = ParseCount(token);
      FIREFLEET_THROW_UNLESS(level.has_value(), "terrain ", name, ": non-numeric grey level '",
                             token, "' at row ", k / width, ", col ", k % width);
      check_level(*level, k);
      ++k;
    }
    FIREFLEET_THROW_UNLESS(k == cells, "terrain ", name, ": P2 raster has ", k,
                           " values, expected ", cells, " (", width, " x ", height, ")");
  }
  return Terrain(static_cast<int>(height), static_cast<int>(width), std::move(elevation), per_cell,
                 name);
}

// The numbers of a CSV grid: one row per line, comma-separated; `#` lines are comments (their
// scale words collected), blank lines skipped. `what` and `unit` word the errors.
struct CsvGrid {
  int height = 0;
  int width = 0;
  std::vector<double> values;  // row-major
  ScaleWords scale;
};

CsvGrid ReadCsvGrid(std::string_view data, const std::string& name, const char* what,
                    const char* unit) {
  CsvGrid grid;
  grid.width = -1;
  int line_no = 0;
  size_t pos = 0;
  while (pos < data.size()) {
    const size_t end = std::min(data.find('\n', pos), data.size());
    const std::string_view line = Trim(data.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (line.empty()) continue;
    if (line.front() == '#') {
      ReadScaleWords(line.substr(1), name, grid.scale);
      continue;
    }
    int fields = 0;
    size_t field_start = 0;
    while (true) {
      const size_t comma = std::min(line.find(',', field_start), line.size());
      const std::string_view token = Trim(line.substr(field_start, comma - field_start));
      const std::optional<double> v = ParseDouble(token);
      FIREFLEET_THROW_UNLESS(v.has_value(), what, " ", name, ": line ", line_no, ", field ",
                             fields + 1, ": '", token, "' is not a finite number (", unit, ")");
      grid.values.push_back(*v);
      ++fields;
      if (comma >= line.size()) break;
      field_start = comma + 1;
    }
    FIREFLEET_THROW_UNLESS(grid.width < 0 || fields == grid.width, what, " ", name, ": line ",
                           line_no, " has ", fields, " values, the rows above have ", grid.width);
    grid.width = fields;
    ++grid.height;
  }
  FIREFLEET_THROW_UNLESS(grid.height > 0, what, " ", name, ": no rows of values");
  return grid;
}

Terrain ParseCsv(std::string_view data, const std::string& name, const TerrainScale& scale) {
  FIREFLEET_THROW_UNLESS(!scale.metres_per_level.has_value(), "terrain ", name,
                         ": metres_per_level applies to PGM files only (CSV holds metres)");
  CsvGrid grid = ReadCsvGrid(data, name, "terrain", "metres");
  const double per_cell = ScaleValue(scale.metres_per_cell, grid.scale.metres_per_cell,
                                     kDefaultMetresPerCell, "metres_per_cell", name);
  return Terrain(grid.height, grid.width, std::move(grid.values), per_cell, name);
}

// The whole file, or one error naming it.
std::string ReadWholeFile(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  FIREFLEET_THROW_UNLESS(in.good(), what, " ", path, ": cannot open the file");
  std::string contents((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  FIREFLEET_THROW_UNLESS(!in.bad(), what, " ", path, ": read error");
  return contents;
}

}  // namespace

Terrain ParseTerrain(std::string_view contents, const std::string& name,
                     const TerrainScale& scale) {
  if (EndsWith(name, ".pgm")) return ParsePgm(contents, name, scale);
  if (EndsWith(name, ".csv")) return ParseCsv(contents, name, scale);
  FIREFLEET_THROW("terrain ", name, ": unknown format (expected a .pgm or .csv file)");
}

Terrain LoadTerrain(const std::string& path, const TerrainScale& scale) {
  return ParseTerrain(ReadWholeFile(path, "terrain"), path, scale);
}

FuelMap ParseFuelMap(std::string_view contents, const std::string& name) {
  FIREFLEET_THROW_UNLESS(EndsWith(name, ".csv"), "fuel map ", name,
                         ": unknown format (expected a .csv file of beta values)");
  CsvGrid grid = ReadCsvGrid(contents, name, "fuel map", "beta values");
  for (size_t i = 0; i < grid.values.size(); ++i) {
    FIREFLEET_THROW_UNLESS(grid.values[i] >= 0.0 && grid.values[i] <= 1.0, "fuel map ", name,
                           ": beta of cell (", i / grid.width, ", ", i % grid.width,
                           ") must be in [0, 1], got ", grid.values[i]);
  }
  return FuelMap{grid.height, grid.width, std::move(grid.values), name};
}

FuelMap LoadFuelMap(const std::string& path) {
  return ParseFuelMap(ReadWholeFile(path, "fuel map"), path);
}

}  // namespace firefleet::core
