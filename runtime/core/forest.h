// The stochastic lattice forest of SPEC §1: Healthy / OnFire / Burnt trees on an H x W grid,
// 4-neighbour spread, synchronous model updates and retardant that lowers the chance that a
// burning tree keeps burning. Optionally wind and terrain make each neighbour's spread
// probability direction-dependent (Alexandridis et al. 2008; docs/design.md).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "runtime/core/geometry.h"
#include "runtime/core/rng.h"
#include "runtime/core/terrain.h"

namespace firefleet::core {

// Cell states; the numeric codes are also the camera-pixel codes.
enum class Tree : std::uint8_t { kHealthy = 0, kOnFire = 1, kBurnt = 2 };

// A lattice cell by (row, col), row 0 at the top.
struct Cell {
  int row = 0;
  int col = 0;
  friend constexpr bool operator==(Cell a, Cell b) = default;
};

// Parameters of the fire model. Names follow SPEC §1: `p_spread` is the probability that one
// burning neighbour ignites a healthy tree (the paper's alpha is 1 - p_spread).
struct ForestParams {
  int height = 50;
  int width = 50;
  double p_spread = 0.2763;
  double beta = 0.9048;  // P(a burning tree keeps burning) without retardant
  double delta_beta = 0.54289;  // reduction of beta on a tree that received retardant
  // Wind (docs/design.md "Wind, terrain and several ignitions"): speed V in m/s (0 = none) and
  // the direction it blows to in degrees, agent frame (SPEC §2): 0 = +x (increasing col),
  // 90 = +y (towards row 0), counter-clockwise.
  double wind_speed = 0.0;
  double wind_direction = 0.0;
  // Elevation under the forest (height x width cells); null = flat. Shared read-only by copies.
  std::shared_ptr<const Terrain> terrain = nullptr;
  // Per-cell beta (height x width) replacing `beta`; null = `beta` everywhere. A treated tree
  // keeps burning with max(0, beta_i - delta_beta).
  std::shared_ptr<const FuelMap> fuel = nullptr;

  // Throws firefleet::Error naming the first bad value.
  void Validate() const;
  // True when every neighbour's spread probability is p_spread (no wind, flat or no terrain):
  // the forest then takes SPEC §1's exact update.
  bool Isotropic() const;
};

// Wind coefficients of Alexandridis et al. 2008, in s/m: p_w = exp(c1 V) exp(V c2 (cos(theta) - 1)).
inline constexpr double kWindC1 = 0.045;
inline constexpr double kWindC2 = 0.131;

// Lattice sides of a cell, in the order of Forest's neighbour bits: the neighbour above (row - 1),
// below (row + 1), left (col - 1), right (col + 1).
enum class Side : std::uint8_t { kAbove = 0, kBelow = 1, kLeft = 2, kRight = 3 };
// The wind factor p_w for fire spreading from the neighbour on `side` of a cell into that cell
// (e.g. from the cell above: spreading towards -y, 270 degrees).
double WindFactor(double wind_speed, double wind_direction_deg, Side side);

// The F x F block centred in an H x W lattice (for 50 x 50, F = 4: rows/cols 23..26).
std::vector<Cell> CenteredBlock(int height, int width, int f);

class Forest {
 public:
  // All trees healthy except `initial_fire`; each listed cell must lie inside the lattice.
  Forest(const ForestParams& params, std::span<const Cell> initial_fire);

  const ForestParams& params() const { return params_; }
  int height() const { return params_.height; }
  int width() const { return params_.width; }
  int size() const { return params_.height * params_.width; }

  bool Inside(int row, int col) const {
    return row >= 0 && row < params_.height && col >= 0 && col < params_.width;
  }
  // State of (row, col); cells outside the lattice read Healthy (they never burn).
  Tree At(int row, int col) const {
    return Inside(row, col) ? cells_[Index(row, col)] : Tree::kHealthy;
  }
  // Row-major cells, size() entries.
  const std::vector<Tree>& cells() const { return cells_; }

  // Records that retardant was dumped on (row, col) since the last update. Returns true when the
  // cell is inside and on fire (only then does the drop have an effect); drops never compound.
  bool DropRetardant(int row, int col);
  bool HasRetardant(int row, int col) const {
    return Inside(row, col) && retardant_[Index(row, col)] != 0;
  }

  // One synchronous model update drawn from `rng`; clears all retardant marks.
  void Update(Rng& rng);

  // P(the burning neighbour on `side` of healthy (row, col) ignites it in one update), i.e.
  // p_spread * p_w * p_s clipped to [0, 1]; p_spread when isotropic. (row, col) and that
  // neighbour must be inside. A healthy tree with several burning neighbours ignites with
  // 1 - prod(1 - p) over them.
  double SpreadProbability(int row, int col, Side side) const;

  // Model updates applied so far.
  int t() const { return t_; }
  int healthy() const { return healthy_; }
  int on_fire() const { return static_cast<int>(burning_.size()); }
  int burnt() const { return size() - healthy_ - on_fire(); }
  bool HasFire() const { return !burning_.empty(); }
  // Fraction of healthy trees, the paper's metric f.
  double HealthyFraction() const { return static_cast<double>(healthy_) / size(); }
  // Row-major indices of the burning cells.
  std::span<const int> burning() const { return burning_; }

  // FNV-1a 64 over (height, width, cells); the contract's `forest_digest` is DigestHex().
  std::uint64_t Digest() const;
  std::string DigestHex() const;
  static std::string DigestHex(std::uint64_t digest);

  // Replaces the lattice (checkpoint restore). `cells` must have size() entries of codes 0..2.
  void Restore(std::span<const Tree> cells, int t);

 private:
  int Index(int row, int col) const { return row * params_.width + col; }
  template <bool kIsotropic, bool kUniformBeta>
  void UpdateImpl(Rng& rng);

  ForestParams params_;
  std::vector<Tree> cells_;
  std::vector<std::uint8_t> retardant_;
  std::vector<int> burning_;
  int healthy_ = 0;
  int t_ = 0;
  std::array<double, 5> ignite_{};  // P(ignite | n burning neighbours), n = 0..4 (isotropic)
  bool isotropic_ = true;
  // Not isotropic: 1 - SpreadProbability(cell, side) at [4 * cell + side] (0 for sides outside).
  std::vector<double> no_spread_;
  // With a fuel map: P(keep burning) per cell without and with retardant.
  std::vector<double> stay_, stay_treated_;
  // Scratch buffers reused by Update() so a model update does not allocate.
  std::vector<int> next_burning_, newly_burnt_, candidates_, merged_;
  std::vector<std::uint32_t> stamp_;
  // Bit k set when neighbour k of the cell is inside: 1 above (i - W), 2 below (i + W), 4 left,
  // 8 right (no divisions in Update).
  std::vector<std::uint8_t> neighbours_;
  std::uint32_t stamp_value_ = 0;
};

// Agent-frame <-> lattice conversions (SPEC §2): x = col + 1, y = H - row.
inline Vec2i CellToAgentFrame(int height, Cell c) { return {c.col + 1, height - c.row}; }
inline Cell AgentFrameToCell(int height, Vec2i p) { return {height - p.y, p.x - 1}; }

// Mean agent-frame position of the burnt trees; nullopt when none is burnt.
std::optional<Vec2d> BurntCentroid(const Forest& forest);

}  // namespace firefleet::core
