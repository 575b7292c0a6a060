#include "runtime/core/forest.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "runtime/core/bytes.h"
#include "runtime/core/check.h"

namespace firefleet::core {

void ForestParams::Validate() const {
  FIREFLEET_THROW_UNLESS(height > 0 && width > 0, "forest size must be positive, got ", height,
                         " x ", width);
  FIREFLEET_THROW_UNLESS(static_cast<long long>(height) * width <= 4'000'000,
                         "forest too large: ", height, " x ", width, " (at most 4e6 cells)");
  FIREFLEET_THROW_UNLESS(p_spread >= 0.0 && p_spread <= 1.0, "p_spread must be in [0, 1], got ",
                         p_spread);
  FIREFLEET_THROW_UNLESS(beta >= 0.0 && beta <= 1.0, "beta must be in [0, 1], got ", beta);
  FIREFLEET_THROW_UNLESS(delta_beta >= 0.0 && delta_beta <= beta,
                         "delta_beta must be in [0, beta], got ", delta_beta, " with beta ", beta);
  FIREFLEET_THROW_UNLESS(std::isfinite(wind_speed) && wind_speed >= 0.0 && wind_speed <= 60.0,
                         "--wind-speed must be in [0, 60] m/s, got ", wind_speed);
  FIREFLEET_THROW_UNLESS(std::isfinite(wind_direction),
                         "--wind-direction must be a finite angle in degrees, got ",
                         wind_direction);
  if (terrain) {
    FIREFLEET_THROW_UNLESS(terrain->height() == height && terrain->width() == width, "terrain ",
                           terrain->source(), " is ", terrain->height(), " x ", terrain->width(),
                           " cells, the forest is ", height, " x ", width);
  }
  if (fuel) {
    FIREFLEET_THROW_UNLESS(fuel->height == height && fuel->width == width &&
                               fuel->beta.size() == static_cast<size_t>(height) * width,
                           "fuel map ", fuel->source, " is ", fuel->height, " x ", fuel->width,
                           " cells, the forest is ", height, " x ", width);
  }
}

bool ForestParams::Isotropic() const {
  return wind_speed == 0.0 && (terrain == nullptr || terrain->Flat());
}

double WindFactor(double wind_speed, double wind_direction_deg, Side side) {
  // Direction of spread from the neighbour into the cell, agent frame (y up = towards row 0).
  static constexpr double kSpreadDeg[4] = {270.0, 90.0, 0.0, 180.0};
  const double theta = (kSpreadDeg[static_cast<int>(side)] - wind_direction_deg) *
                       (std::numbers::pi / 180.0);
  return std::exp(kWindC1 * wind_speed) * std::exp(wind_speed * kWindC2 * (std::cos(theta) - 1.0));
}

std::vector<Cell> CenteredBlock(int height, int width, int f) {
  FIREFLEET_THROW_UNLESS(f >= 0, "fire block size must be >= 0, got ", f);
  FIREFLEET_THROW_UNLESS(f <= height && f <= width, "a ", f, " x ", f,
                         " fire does not fit in a ", height, " x ", width, " forest");
  const int r0 = (height - f) / 2;
  const int c0 = (width - f) / 2;
  std::vector<Cell> cells;
  cells.reserve(static_cast<size_t>(f) * f);
  for (int r = r0; r < r0 + f; ++r) {
    for (int c = c0; c < c0 + f; ++c) cells.push_back({r, c});
  }
  return cells;
}

Forest::Forest(const ForestParams& params, std::span<const Cell> initial_fire) : params_(params) {
  params_.Validate();
  cells_.assign(size(), Tree::kHealthy);
  retardant_.assign(size(), 0);
  stamp_.assign(size(), 0);
  neighbours_.resize(size());
  for (int r = 0; r < height(); ++r) {
    for (int c = 0; c < width(); ++c) {
      neighbours_[Index(r, c)] = static_cast<std::uint8_t>((r > 0 ? 1 : 0) | (r + 1 < height() ? 2 : 0) |
                                                           (c > 0 ? 4 : 0) | (c + 1 < width() ? 8 : 0));
    }
  }
  for (const Cell& c : initial_fire) {
    FIREFLEET_THROW_UNLESS(Inside(c.row, c.col), "initial fire cell (", c.row, ", ", c.col,
                           ") is outside the ", height(), " x ", width(), " forest");
    const int i = Index(c.row, c.col);
    if (cells_[i] == Tree::kOnFire) continue;  // duplicates in the list are harmless
    cells_[i] = Tree::kOnFire;
    burning_.push_back(i);
  }
  std::sort(burning_.begin(), burning_.end());
  healthy_ = size() - static_cast<int>(burning_.size());
  for (int n = 0; n <= 4; ++n) ignite_[n] = 1.0 - std::pow(1.0 - params_.p_spread, n);
  if (params_.fuel) {
    stay_ = params_.fuel->beta;
    stay_treated_.resize(stay_.size());
    for (size_t i = 0; i < stay_.size(); ++i) {
      stay_treated_[i] = std::max(0.0, stay_[i] - params_.delta_beta);
    }
  }
  isotropic_ = params_.Isotropic();
  if (!isotropic_) {
    // Per cell and side: p_spread * p_w(side) * p_s(neighbour -> cell), clipped to [0, 1].
    std::array<double, 4> wind{};
    for (int k = 0; k < 4; ++k) {
      wind[k] = WindFactor(params_.wind_speed, params_.wind_direction, static_cast<Side>(k));
    }
    static constexpr int kDr[4] = {-1, 1, 0, 0};
    static constexpr int kDc[4] = {0, 0, -1, 1};
    const Terrain* terrain = params_.terrain.get();
    no_spread_.assign(4 * static_cast<size_t>(size()), 0.0);
    for (int r = 0; r < height(); ++r) {
      for (int c = 0; c < width(); ++c) {
        for (int k = 0; k < 4; ++k) {
          const int nr = r + kDr[k];
          const int nc = c + kDc[k];
          if (!Inside(nr, nc)) continue;
          const double slope = terrain ? terrain->SlopeFactor(nr, nc, r, c) : 1.0;
          const double p = std::clamp(params_.p_spread * wind[k] * slope, 0.0, 1.0);
          no_spread_[4 * Index(r, c) + k] = 1.0 - p;
        }
      }
    }
  }
}

double Forest::SpreadProbability(int row, int col, Side side) const {
  if (isotropic_) return params_.p_spread;
  return 1.0 - no_spread_[4 * Index(row, col) + static_cast<int>(side)];
}

bool Forest::DropRetardant(int row, int col) {
  if (!Inside(row, col)) return false;
  const int i = Index(row, col);
  if (cells_[i] != Tree::kOnFire) return false;
  retardant_[i] = 1;
  return true;
}

void Forest::Update(Rng& rng) {
  const bool uniform_beta = stay_.empty();
  if (isotropic_ && uniform_beta) {
    UpdateImpl<true, true>(rng);  // SPEC §1 exactly
  } else if (isotropic_) {
    UpdateImpl<true, false>(rng);
  } else if (uniform_beta) {
    UpdateImpl<false, true>(rng);
  } else {
    UpdateImpl<false, false>(rng);
  }
}

template <bool kIsotropic, bool kUniformBeta>
void Forest::UpdateImpl(Rng& rng) {
  const int w = params_.width;
  const double stay = params_.beta;
  const double stay_treated = params_.beta - params_.delta_beta;

  next_burning_.clear();
  newly_burnt_.clear();
  candidates_.clear();
  if (++stamp_value_ == 0) {  // wrapped: reset the marks
    std::fill(stamp_.begin(), stamp_.end(), 0);
    stamp_value_ = 1;
  }

  // Burning trees: keep burning or burn out. Collect their healthy neighbours on the way; only
  // those can ignite, so only cells near the fire take random draws.
  for (const int i : burning_) {
    double p_stay;
    if constexpr (kUniformBeta) {
      p_stay = retardant_[i] ? stay_treated : stay;
    } else {
      p_stay = retardant_[i] ? stay_treated_[i] : stay_[i];
    }
    if (rng.UniformDouble() < p_stay) {
      next_burning_.push_back(i);
    } else {
      newly_burnt_.push_back(i);
    }
    retardant_[i] = 0;
    const unsigned m = neighbours_[i];
    const int nbrs[4] = {m & 1 ? i - w : -1, m & 2 ? i + w : -1, m & 4 ? i - 1 : -1,
                         m & 8 ? i + 1 : -1};
    for (const int j : nbrs) {
      if (j >= 0 && cells_[j] == Tree::kHealthy && stamp_[j] != stamp_value_) {
        stamp_[j] = stamp_value_;
        candidates_.push_back(j);
      }
    }
  }

  // Healthy candidates ignite from the current (pre-update) state: one draw each, against
  // 1 - prod over burning neighbours of (1 - their spread probability).
  const size_t still_burning = next_burning_.size();
  for (const int j : candidates_) {
    const unsigned m = neighbours_[j];
    if constexpr (kIsotropic) {
      int n = 0;
      n += (m & 1) && cells_[j - w] == Tree::kOnFire;
      n += (m & 2) && cells_[j + w] == Tree::kOnFire;
      n += (m & 4) && cells_[j - 1] == Tree::kOnFire;
      n += (m & 8) && cells_[j + 1] == Tree::kOnFire;
      if (rng.UniformDouble() < ignite_[n]) next_burning_.push_back(j);
    } else {
      const double* no_spread = &no_spread_[4 * static_cast<size_t>(j)];
      double none = 1.0;
      if ((m & 1) && cells_[j - w] == Tree::kOnFire) none *= no_spread[0];
      if ((m & 2) && cells_[j + w] == Tree::kOnFire) none *= no_spread[1];
      if ((m & 4) && cells_[j - 1] == Tree::kOnFire) none *= no_spread[2];
      if ((m & 8) && cells_[j + 1] == Tree::kOnFire) none *= no_spread[3];
      if (rng.UniformDouble() < 1.0 - none) next_burning_.push_back(j);
    }
  }

  // Commit all next states at once.
  for (const int i : newly_burnt_) cells_[i] = Tree::kBurnt;
  for (size_t k = still_burning; k < next_burning_.size(); ++k) {
    cells_[next_burning_[k]] = Tree::kOnFire;
  }
  healthy_ -= static_cast<int>(next_burning_.size() - still_burning);
  // Keep the burning list in index order, so the draw order of the next update depends only on
  // the lattice (a restored checkpoint then continues exactly).
  std::sort(next_burning_.begin() + still_burning, next_burning_.end());
  merged_.resize(next_burning_.size());
  std::merge(next_burning_.begin(), next_burning_.begin() + still_burning,
             next_burning_.begin() + still_burning, next_burning_.end(), merged_.begin());
  burning_.swap(merged_);
  ++t_;
}

std::uint64_t Forest::Digest() const {
  std::uint64_t hash = kFnv1a64Basis;
  auto mix = [&hash](std::uint8_t byte) { hash = Fnv1a64Mix(hash, byte); };
  for (int shift = 0; shift < 32; shift += 8) mix(static_cast<std::uint8_t>(height() >> shift));
  for (int shift = 0; shift < 32; shift += 8) mix(static_cast<std::uint8_t>(width() >> shift));
  for (const Tree t : cells_) mix(static_cast<std::uint8_t>(t));
  return hash;
}

std::string Forest::DigestHex(std::uint64_t digest) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(digest));
  return buf;
}

std::string Forest::DigestHex() const { return DigestHex(Digest()); }

std::optional<Vec2d> BurntCentroid(const Forest& forest) {
  long long n = 0;
  long long sx = 0;
  long long sy = 0;
  for (int r = 0; r < forest.height(); ++r) {
    for (int c = 0; c < forest.width(); ++c) {
      if (forest.At(r, c) != Tree::kBurnt) continue;
      const Vec2i p = CellToAgentFrame(forest.height(), {r, c});
      sx += p.x;
      sy += p.y;
      ++n;
    }
  }
  if (n == 0) return std::nullopt;
  return Vec2d{static_cast<double>(sx) / n, static_cast<double>(sy) / n};
}

void Forest::Restore(std::span<const Tree> cells, int t) {
  FIREFLEET_THROW_UNLESS(static_cast<int>(cells.size()) == size(), "forest restore: ",
                         cells.size(), " cells given, ", size(), " expected");
  FIREFLEET_THROW_UNLESS(t >= 0, "forest restore: negative t ", t);
  burning_.clear();
  healthy_ = 0;
  for (int i = 0; i < size(); ++i) {
    const auto code = static_cast<std::uint8_t>(cells[i]);
    FIREFLEET_THROW_UNLESS(code <= 2, "forest restore: bad cell code ", int{code});
    cells_[i] = cells[i];
    retardant_[i] = 0;
    if (cells[i] == Tree::kOnFire) burning_.push_back(i);
    if (cells[i] == Tree::kHealthy) ++healthy_;
  }
  t_ = t;
}

}  // namespace firefleet::core
