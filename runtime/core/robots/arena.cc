#include "runtime/core/robots/arena.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>

#include <boost/program_options.hpp>

#include "runtime/core/check.h"

namespace firefleet::core::robots {
namespace {

namespace po = boost::program_options;

constexpr double kFitToleranceM = 1e-9;  // 12 cells of 1/6 m span the 2 m arena exactly

double Deg(double rad) { return rad * 180.0 / std::numbers::pi; }
double Rad(double deg) { return deg * std::numbers::pi / 180.0; }

// R(rotation) * v and its transpose.
Vec2d Rotate(double angle, Vec2d v) {
  const double c = std::cos(angle);
  const double s = std::sin(angle);
  return {c * v.x - s * v.y, s * v.x + c * v.y};
}

void RequirePositive(double value, const char* key) {
  FIREFLEET_THROW_UNLESS(std::isfinite(value) && value > 0.0, key, " must be > 0, got ", value);
}

}  // namespace

void Arena::Validate(int forest_side) const {
  for (const auto& [value, key] : {std::pair{x_min, "arena.x_min"}, {x_max, "arena.x_max"},
                                   {y_min, "arena.y_min"}, {y_max, "arena.y_max"},
                                   {origin_x, "lattice.origin_x"}, {origin_y, "lattice.origin_y"},
                                   {rotation_rad, "lattice.rotation_deg"},
                                   {arrival_margin_m, "arrival.margin"}}) {
    FIREFLEET_THROW_UNLESS(std::isfinite(value), key, " must be a finite number, got ", value);
  }
  FIREFLEET_THROW_UNLESS(x_max > x_min, "arena.x_max (", x_max, ") must be greater than arena.x_min (",
                         x_min, ")");
  FIREFLEET_THROW_UNLESS(y_max > y_min, "arena.y_max (", y_max, ") must be greater than arena.y_min (",
                         y_min, ")");
  RequirePositive(cell_size_m, "lattice.cell_size");
  RequirePositive(vehicle.diameter_m, "vehicle.diameter");
  RequirePositive(vehicle.max_linear_mps, "vehicle.max_linear");
  RequirePositive(vehicle.max_angular_radps, "vehicle.max_angular");
  RequirePositive(vehicle.control_period_s, "vehicle.control_period");
  RequirePositive(vehicle.wheel_radius_m, "vehicle.wheel_radius");
  RequirePositive(vehicle.base_length_m, "vehicle.base_length");
  FIREFLEET_THROW_UNLESS(vehicle.base_length_m <= vehicle.diameter_m, "vehicle.base_length (",
                         vehicle.base_length_m, ") must not exceed vehicle.diameter (",
                         vehicle.diameter_m, "): the wheels sit inside the body");
  RequirePositive(safety.collision_diameter_m, "safety.collision_diameter");
  RequirePositive(safety.safety_distance_m, "safety.safety_distance");
  RequirePositive(safety.barrier_gain, "safety.barrier_gain");
  RequirePositive(arrival_timeout_s, "arrival.timeout");
  FIREFLEET_THROW_UNLESS(std::isfinite(safety.collision_offset_m) && safety.collision_offset_m >= 0,
                         "safety.collision_offset must be >= 0, got ", safety.collision_offset_m);
  FIREFLEET_THROW_UNLESS(std::abs(arrival_margin_m) < cell_size_m / 2, "arrival.margin (",
                         arrival_margin_m, ") must be smaller than half of lattice.cell_size (",
                         cell_size_m / 2, ")");
  FIREFLEET_THROW_UNLESS(safety.safety_distance_m >= safety.collision_diameter_m,
                         "safety.safety_distance (", safety.safety_distance_m,
                         ") must be >= safety.collision_diameter (", safety.collision_diameter_m,
                         "): the barrier would allow collisions");
  // Two robots sharing a cell park at opposite corner slots (SlotOffset() along both axes).
  // Whatever their headings, their controlled points are then at least this far apart.
  const double a = SlotOffset();
  const double slot_gap = 2.0 * std::numbers::sqrt2 * a - 2.0 * safety.collision_offset_m;
  FIREFLEET_THROW_UNLESS(a > 0 && slot_gap >= safety.safety_distance_m,
                         "safety.safety_distance (", safety.safety_distance_m,
                         ") is too large for lattice.cell_size (", cell_size_m,
                         "): two robots at opposite slots of one cell (", a,
                         " m from its centre, inside the arrival square) keep only ", slot_gap,
                         " m between their control points");
  FIREFLEET_THROW_UNLESS(2 * WallClearance() + 2 * kWallSlackM < std::min(x_max - x_min, y_max - y_min),
                         "vehicle.diameter (", vehicle.diameter_m, ") does not fit the arena bounds");
  if (forest_side <= 0) return;
  // The (N + 2) x (N + 2) frame: every cell square, i.e. the frame's four corners, inside.
  const double lo = -0.5;
  const double hi = forest_side + 1.5;
  const Vec2d o = Origin(forest_side);
  for (const Vec2d corner : {Vec2d{lo, lo}, Vec2d{lo, hi}, Vec2d{hi, lo}, Vec2d{hi, hi}}) {
    const Vec2d r = Rotate(rotation_rad, {corner.x * cell_size_m, corner.y * cell_size_m});
    const Vec2d p{o.x + r.x, o.y + r.y};
    FIREFLEET_THROW_UNLESS(p.x >= x_min - kFitToleranceM && p.x <= x_max + kFitToleranceM &&
                               p.y >= y_min - kFitToleranceM && p.y <= y_max + kFitToleranceM,
                           "a forest of side ", forest_side, " and its rim (", forest_side + 2,
                           " x ", forest_side + 2, " cells of lattice.cell_size ", cell_size_m,
                           " m = ", (forest_side + 2) * cell_size_m,
                           " m) does not fit the bounds [arena.x_min, arena.x_max] x "
                           "[arena.y_min, arena.y_max] = [",
                           x_min, ", ", x_max, "] x [", y_min, ", ", y_max, "]: corner (", p.x,
                           ", ", p.y, ") is outside");
  }
}

Vec2d Arena::Origin(int forest_side) const {
  if (!centred) return {origin_x, origin_y};
  const double half = (forest_side + 1) * cell_size_m / 2;  // frame centre, agent-frame metres
  const Vec2d r = Rotate(rotation_rad, {half, half});
  return {(x_min + x_max) / 2 - r.x, (y_min + y_max) / 2 - r.y};
}

Vec2d Arena::CellCentre(int forest_side, Vec2i c) const {
  const Vec2d o = Origin(forest_side);
  const Vec2d r = Rotate(rotation_rad, {c.x * cell_size_m, c.y * cell_size_m});
  return {o.x + r.x, o.y + r.y};
}

Vec2i Arena::CellOf(int forest_side, Vec2d p) const {
  const Vec2d o = Origin(forest_side);
  const Vec2d q = Rotate(-rotation_rad, {p.x - o.x, p.y - o.y});
  return {static_cast<int>(std::lround(q.x / cell_size_m)),
          static_cast<int>(std::lround(q.y / cell_size_m))};
}

bool Arena::Arrived(int forest_side, Vec2d p, Vec2i c) const {
  const Vec2d centre = CellCentre(forest_side, c);
  const Vec2d q = Rotate(-rotation_rad, {p.x - centre.x, p.y - centre.y});
  const double half = cell_size_m / 2 - arrival_margin_m;
  return std::abs(q.x) <= half && std::abs(q.y) <= half;
}

bool Arena::CellInside(int forest_side, Vec2i c) const {
  const Vec2d p = CellCentre(forest_side, c);
  const double r = vehicle.diameter_m / 2;
  return p.x - r >= x_min && p.x + r <= x_max && p.y - r >= y_min && p.y + r <= y_max;
}

Vec2d Arena::ClampInside(Vec2d p) const {
  const double m = WallClearance() + kWallSlackM;
  return {std::clamp(p.x, x_min + m, x_max - m), std::clamp(p.y, y_min + m, y_max - m)};
}

Arena ParseArena(const std::string& text, const std::string& name) {
  Arena a;
  double rotation_deg = Deg(a.rotation_rad);
  po::options_description desc;
  // Every key has the built-in default (the Robotarium) when the file leaves it out.
  desc.add_options()
      ("arena.x_min", po::value(&a.x_min)->default_value(a.x_min))
      ("arena.x_max", po::value(&a.x_max)->default_value(a.x_max))
      ("arena.y_min", po::value(&a.y_min)->default_value(a.y_min))
      ("arena.y_max", po::value(&a.y_max)->default_value(a.y_max))
      ("lattice.cell_size", po::value(&a.cell_size_m)->default_value(a.cell_size_m))
      ("lattice.centred", po::value(&a.centred)->default_value(a.centred))
      ("lattice.origin_x", po::value(&a.origin_x)->default_value(a.origin_x))
      ("lattice.origin_y", po::value(&a.origin_y)->default_value(a.origin_y))
      ("lattice.rotation_deg", po::value(&rotation_deg)->default_value(rotation_deg))
      ("vehicle.diameter", po::value(&a.vehicle.diameter_m)->default_value(a.vehicle.diameter_m))
      ("vehicle.max_linear",
       po::value(&a.vehicle.max_linear_mps)->default_value(a.vehicle.max_linear_mps))
      ("vehicle.max_angular",
       po::value(&a.vehicle.max_angular_radps)->default_value(a.vehicle.max_angular_radps))
      ("vehicle.control_period",
       po::value(&a.vehicle.control_period_s)->default_value(a.vehicle.control_period_s))
      ("vehicle.wheel_radius",
       po::value(&a.vehicle.wheel_radius_m)->default_value(a.vehicle.wheel_radius_m))
      ("vehicle.base_length",
       po::value(&a.vehicle.base_length_m)->default_value(a.vehicle.base_length_m))
      ("safety.collision_diameter",
       po::value(&a.safety.collision_diameter_m)->default_value(a.safety.collision_diameter_m))
      ("safety.collision_offset",
       po::value(&a.safety.collision_offset_m)->default_value(a.safety.collision_offset_m))
      ("safety.safety_distance",
       po::value(&a.safety.safety_distance_m)->default_value(a.safety.safety_distance_m))
      ("safety.barrier_gain",
       po::value(&a.safety.barrier_gain)->default_value(a.safety.barrier_gain))
      ("arrival.margin", po::value(&a.arrival_margin_m)->default_value(a.arrival_margin_m))
      ("arrival.timeout", po::value(&a.arrival_timeout_s)->default_value(a.arrival_timeout_s));
  try {
    std::istringstream in(text);
    po::variables_map vm;
    po::store(po::parse_config_file(in, desc, /*allow_unregistered=*/false), vm);
    po::notify(vm);
    a.rotation_rad = Rad(rotation_deg);
    a.Validate();
  } catch (const po::error& e) {
    throw Error(name + ": " + e.what());
  } catch (const Error& e) {
    throw Error(name + ": " + e.what());
  }
  return a;
}

Arena LoadArenaFile(const std::string& path) {
  std::ifstream in(path);
  FIREFLEET_THROW_UNLESS(in.good(), path, ": cannot open the arena file");
  std::ostringstream text;
  text << in.rdbuf();
  return ParseArena(text.str(), path);
}

std::string ArenaToIni(const Arena& a) {
  std::ostringstream out;
  out.precision(17);
  out << "[arena]\nx_min = " << a.x_min << "\nx_max = " << a.x_max << "\ny_min = " << a.y_min
      << "\ny_max = " << a.y_max << "\n\n[lattice]\ncell_size = " << a.cell_size_m
      << "\ncentred = " << (a.centred ? "true" : "false") << "\norigin_x = " << a.origin_x
      << "\norigin_y = " << a.origin_y << "\nrotation_deg = " << Deg(a.rotation_rad)
      << "\n\n[vehicle]\ndiameter = " << a.vehicle.diameter_m
      << "\nmax_linear = " << a.vehicle.max_linear_mps
      << "\nmax_angular = " << a.vehicle.max_angular_radps
      << "\ncontrol_period = " << a.vehicle.control_period_s
      << "\nwheel_radius = " << a.vehicle.wheel_radius_m
      << "\nbase_length = " << a.vehicle.base_length_m
      << "\n\n[safety]\ncollision_diameter = " << a.safety.collision_diameter_m
      << "\ncollision_offset = " << a.safety.collision_offset_m
      << "\nsafety_distance = " << a.safety.safety_distance_m
      << "\nbarrier_gain = " << a.safety.barrier_gain << "\n\n[arrival]\nmargin = "
      << a.arrival_margin_m << "\ntimeout = " << a.arrival_timeout_s << "\n";
  return out.str();
}

}  // namespace firefleet::core::robots
