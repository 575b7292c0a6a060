#include "runtime/core/world.h"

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

namespace {
Forest MakeForest(const WorldConfig& config) {
  config.Validate();
  const std::vector<Cell> fire = config.InitialFire();
  return Forest(config.forest, fire);
}
}  // namespace

World::World(const WorldConfig& config, std::uint64_t seed)
    : config_(config), rng_(seed), forest_(MakeForest(config)) {
  const std::vector<Cell> fire = config_.InitialFire();
  q_fire_ = FireCentre(config_.forest.height, fire);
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
