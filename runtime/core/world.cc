#include "runtime/core/world.h"

#include <algorithm>

#include "runtime/core/check.h"
#include "runtime/core/enum_names.h"

namespace firefleet::core {

void WorldConfig::Validate() const {
  forest.Validate();
  if (initial_fire.empty()) {
    FIREFLEET_THROW_UNLESS(fires >= 1, "--fires must be >= 1, got ", fires);
    FIREFLEET_THROW_UNLESS(fires <= forest.height && fires <= forest.width, "a ", fires, " x ",
                           fires, " fire does not fit in a ", forest.height, " x ", forest.width,
                           " forest");
  }
  FIREFLEET_THROW_UNLESS(ignitions >= 1, "--ignitions must be >= 1, got ", ignitions);
  if (ignitions > 1) {
    FIREFLEET_THROW_UNLESS(initial_fire.empty(), "--ignitions ", ignitions,
                           " places F x F blocks; it cannot be combined with an explicit list of "
                           "initial fire cells");
    const long long most = MaxIgnitions(forest.height, forest.width, fires);
    FIREFLEET_THROW_UNLESS(ignitions <= most, "--ignitions ", ignitions, ": at most ", most,
                           " non-overlapping ", fires, " x ", fires, " blocks fit in a ",
                           forest.height, " x ", forest.width, " forest");
  }
  FIREFLEET_THROW_UNLESS(agents >= 0 && agents <= 10000, "--agents must be in [0, 10000], got ",
                         agents);
  FIREFLEET_THROW_UNLESS(capacity >= 0, "--capacity must be >= 0 (0 = unlimited), got ",
                         capacity);
  FIREFLEET_THROW_UNLESS(u_limit >= 1 && u_limit <= 1000, "--u-limit must be in [1, 1000], got ",
                         u_limit);
  FIREFLEET_THROW_UNLESS(camera_h >= 1 && camera_h <= kMaxCameraSide && camera_h % 2 == 1 &&
                             camera_w >= 1 && camera_w <= kMaxCameraSide && camera_w % 2 == 1,
                         "camera must be odd-sized, at most ", kMaxCameraSide, " x ",
                         kMaxCameraSide, ", got ", camera_h, " x ", camera_w);
  FIREFLEET_THROW_UNLESS(t_limit >= 0, "t_limit must be >= 0, got ", t_limit);
  FIREFLEET_THROW_UNLESS(t_max >= 1, "t_max must be >= 1, got ", t_max);
  FIREFLEET_THROW_UNLESS(starts.empty() || static_cast<int>(starts.size()) == agents, "given ",
                         starts.size(), " start positions for ", agents, " agents");
}

std::vector<Cell> WorldConfig::InitialFire() const {
  if (!initial_fire.empty()) return initial_fire;
  return CenteredBlock(forest.height, forest.width, fires);
}

Frame WorldConfig::AllowedFrame() const {
  return core::AllowedFrame(bounds, forest.height, forest.width);
}

Vec2i ReferenceStart(Rng& rng) {
  static constexpr int kCentres[3] = {8, 24, 40};
  Vec2i p;
  p.x = kCentres[rng.UniformInt(3)] + static_cast<int>(rng.UniformInt(17)) - 8;
  p.y = kCentres[rng.UniformInt(3)] + static_cast<int>(rng.UniformInt(17)) - 8;
  return p;
}

Vec2i UniformStart(Rng& rng, int height, int width) {
  Vec2i p;
  p.x = 1 + static_cast<int>(rng.UniformInt(static_cast<std::uint64_t>(width)));
  p.y = 1 + static_cast<int>(rng.UniformInt(static_cast<std::uint64_t>(height)));
  return p;
}

namespace {
constexpr EnumName<StartMode> kStartModes[] = {{StartMode::kReference, "reference"},
                                               {StartMode::kUniform, "uniform"}};
}  // namespace

StartMode ParseStartMode(const std::string& name) {
  return ParseName<StartMode>(kStartModes, name, "--starts", "a file of 'x y' lines");
}

const char* StartModeName(StartMode mode) { return NameOf<StartMode>(kStartModes, mode); }

Vec2d FireCentre(int height, std::span<const Cell> fire) {
  if (fire.empty()) return {0.0, 0.0};
  double sx = 0.0;
  double sy = 0.0;
  for (const Cell& c : fire) {
    const Vec2i p = CellToAgentFrame(height, c);
    sx += p.x;
    sy += p.y;
  }
  return {sx / fire.size(), sy / fire.size()};
}

long long MaxIgnitions(int height, int width, int f) {
  if (f <= 0) return 0;
  return static_cast<long long>(height / f) * (width / f);
}

std::vector<Cell> PlaceIgnitions(int height, int width, int f, int k, Rng& rng) {
  const long long tiles = MaxIgnitions(height, width, f);
  FIREFLEET_THROW_UNLESS(k >= 0 && k <= tiles, "--ignitions ", k, ": at most ", tiles,
                         " non-overlapping ", f, " x ", f, " blocks fit in a ", height, " x ",
                         width, " forest");
  // Top-left corners (r, c) in [0, H - F] x [0, W - F]; a corner is blocked when its block would
  // overlap a placed one, i.e. it lies within F - 1 rows and cols of that block's corner.
  const int rows = height - f + 1;
  const int cols = width - f + 1;
  std::vector<std::uint8_t> blocked(static_cast<size_t>(rows) * cols, 0);
  long long free_corners = static_cast<long long>(rows) * cols;
  std::vector<Cell> corners;
  corners.reserve(k);
  while (static_cast<int>(corners.size()) < k && free_corners > 0) {
    auto pick = static_cast<long long>(rng.UniformInt(static_cast<std::uint64_t>(free_corners)));
    int index = 0;
    for (;; ++index) {
      if (blocked[index] == 0 && pick-- == 0) break;
    }
    const Cell corner{index / cols, index % cols};
    corners.push_back(corner);
    for (int r = std::max(0, corner.row - f + 1); r <= std::min(rows - 1, corner.row + f - 1); ++r) {
      for (int c = std::max(0, corner.col - f + 1); c <= std::min(cols - 1, corner.col + f - 1);
           ++c) {
        std::uint8_t& b = blocked[static_cast<size_t>(r) * cols + c];
        free_corners -= b == 0;
        b = 1;
      }
    }
  }
  if (static_cast<int>(corners.size()) < k) {
    // Jammed: K distinct tiles of the centred tiling (a partial Fisher-Yates shuffle).
    const int tile_rows = height / f;
    const int tile_cols = width / f;
    const int r0 = (height - tile_rows * f) / 2;
    const int c0 = (width - tile_cols * f) / 2;
    std::vector<int> order(static_cast<size_t>(tiles));
    for (int i = 0; i < static_cast<int>(tiles); ++i) order[i] = i;
    corners.clear();
    for (int i = 0; i < k; ++i) {
      const auto j = i + static_cast<int>(rng.UniformInt(static_cast<std::uint64_t>(tiles - i)));
      std::swap(order[i], order[j]);
      corners.push_back({r0 + order[i] / tile_cols * f, c0 + order[i] % tile_cols * f});
    }
  }
  std::vector<Cell> cells;
  cells.reserve(static_cast<size_t>(k) * f * f);
  for (const Cell& corner : corners) {
    for (int r = corner.row; r < corner.row + f; ++r) {
      for (int c = corner.col; c < corner.col + f; ++c) cells.push_back({r, c});
    }
  }
  return cells;
}

namespace {
// The initial fire of an episode: the config's for one ignition (no draws, so the generator's
// stream is SPEC §1's), else K blocks drawn from `rng`.
std::vector<Cell> DrawInitialFire(const WorldConfig& config, Rng& rng) {
  config.Validate();
  if (config.ignitions <= 1) return config.InitialFire();
  return PlaceIgnitions(config.forest.height, config.forest.width, config.fires,
                        config.ignitions, rng);
}
}  // namespace

World::World(const WorldConfig& config, std::uint64_t seed)
    : config_(config),
      rng_(seed),
      initial_fire_(DrawInitialFire(config, rng_)),
      forest_(config.forest, initial_fire_) {
  q_fire_ = FireCentre(config_.forest.height, initial_fire_);
  poses_.resize(config_.agents);
  for (int k = 0; k < config_.agents; ++k) {
    if (!config_.starts.empty()) {
      poses_[k] = config_.starts[k];
    } else if (config_.start_mode == StartMode::kUniform) {
      poses_[k] = UniformStart(rng_, config_.forest.height, config_.forest.width);
    } else {
      poses_[k] = ReferenceStart(rng_);
    }
  }
}

Image World::Camera(int k) const {
  return TakeImage(forest_, poses_[k], config_.camera_h, config_.camera_w);
}

bool World::Done() const {
  if (!forest_.HasFire()) return true;
  if (config_.t_limit > 0 && forest_.t() >= config_.t_limit) return true;
  return forest_.t() >= config_.t_max;
}

bool World::Step(std::span<const Decision> decisions) {
  FIREFLEET_THROW_UNLESS(static_cast<int>(decisions.size()) == num_agents(), "world step: ",
                         decisions.size(), " decisions for ", num_agents(), " agents");
  const int h = forest_.height();
  for (int k = 0; k < num_agents(); ++k) {
    const Decision& d = decisions[k];
    poses_[k] = poses_[k] + Delta(d.move);
    if (d.drop) {
      const Cell c = AgentFrameToCell(h, poses_[k]);
      drops_ += forest_.DropRetardant(c.row, c.col);
    }
    if (d.to_station) poses_[k] = config_.station;
  }
  return EndStep();
}

bool World::EndStep() {
  ++tau_;
  if (tau_ % config_.u_limit != 0) return false;
  forest_.Update(rng_);
  return true;
}

bool World::Step(std::span<const Decision> decisions, std::span<const Vec2i> final_cells) {
  FIREFLEET_THROW_UNLESS(static_cast<int>(decisions.size()) == num_agents() &&
                             static_cast<int>(final_cells.size()) == num_agents(),
                         "tracked world step: ", decisions.size(), " decisions and ",
                         final_cells.size(), " cells for ", num_agents(), " agents");
  const int h = forest_.height();
  for (int k = 0; k < num_agents(); ++k) {
    const Decision& d = decisions[k];
    const bool arrived = final_cells[k] == Target(k, d);
    if (d.drop && arrived) {
      const Cell c = AgentFrameToCell(h, poses_[k] + Delta(d.move));
      drops_ += forest_.DropRetardant(c.row, c.col);
    }
    poses_[k] = final_cells[k];
  }
  return EndStep();
}

void World::Restore(std::int64_t tau, std::span<const Vec2i> poses, std::int64_t drops) {
  FIREFLEET_THROW_UNLESS(static_cast<int>(poses.size()) == num_agents(), "world restore: ",
                         poses.size(), " poses for ", num_agents(), " agents");
  FIREFLEET_THROW_UNLESS(tau >= 0, "world restore: negative tau ", tau);
  tau_ = tau;
  drops_ = drops;
  poses_.assign(poses.begin(), poses.end());
}

}  // namespace firefleet::core
