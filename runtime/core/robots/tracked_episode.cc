#include "runtime/core/robots/tracked_episode.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <utility>

#include "runtime/core/check.h"

namespace firefleet::core::robots {

TrackedFleet::TrackedFleet(const WorldConfig& config, std::uint64_t seed, Policy* policy,
                           const Arena& arena, std::vector<std::unique_ptr<Vehicle>> vehicles)
    : arena_(arena),
      side_(config.forest.height),
      policy_(policy),
      sim_(config, seed),
      vehicles_(std::move(vehicles)) {
  FIREFLEET_THROW_UNLESS(config.agents == 0 || policy != nullptr,
                         "an episode with agents needs a policy");
  FIREFLEET_THROW_UNLESS(config.forest.height == config.forest.width,
                         "a tracked episode needs a square forest, got ", config.forest.height,
                         " x ", config.forest.width);
  const int n = config.agents;
  FIREFLEET_THROW_UNLESS(static_cast<int>(vehicles_.size()) == n, "a tracked episode of ", n,
                         " agents needs as many vehicles, got ", vehicles_.size());
  arena_.Validate(side_);
  stats_.distance_m.assign(n, 0.0);
  stats_.steps_by_sharing.assign(n + 1, 0);
  stats_.timeouts_by_sharing.assign(n + 1, 0);
  peers_.resize(n);
  targets_.resize(n);
  slots_.resize(n);
  final_cells_.resize(n);
  commands_.resize(n);
  const World& world = sim_.world();
  for (int k = 0; k < n; ++k) {
    const Vec2i start = world.pose(k);
    FIREFLEET_THROW_UNLESS(arena_.CellInside(side_, start), "agent ", k, " starts in cell (",
                           start.x, ", ", start.y, "), outside the arena");
    start_cells_.push_back(start);
    peers_[k] = {k, Pose2{}, start, true, arena_.CellCentre(side_, start), true};
  }
  for (int k = 0; k < n; ++k) {
    slots_[k] = SlotGoal(arena_, side_, k, start_cells_[k], peers_);
    start_poses_.push_back({slots_[k].x, slots_[k].y, std::numbers::pi / 2});
  }
}

void TrackedFleet::PlaceAtStarts() {
  for (int k = 0; k < size(); ++k) {
    vehicles_[k]->Reset(start_poses_[k]);
    peers_[k].pose = vehicles_[k]->pose();
  }
}

void TrackedFleet::DriveToStarts() {
  placing_ = true;
  placement_s_ = 0.0;
  for (int k = 0; k < size(); ++k) {
    vehicles_[k]->SetGoal(slots_[k]);
    vehicles_[k]->SetParkHeading(SlotHeading(arena_, side_, start_cells_[k], slots_[k]));
  }
}

bool TrackedFleet::Arrived(int k, Vec2i cell) const {
  const Pose2 p = vehicles_[k]->pose();
  return arena_.Arrived(side_, {p.x, p.y}, cell);
}

bool TrackedFleet::AllArrived(std::span<const Vec2i> cells) const {
  for (int k = 0; k < size(); ++k) {
    if (!Arrived(k, cells[k])) return false;
  }
  return true;
}

bool TrackedFleet::ControlStep() {
  const double dt = arena_.vehicle.control_period_s;
  if (placing_) {
    if (AllArrived(start_cells_)) {
      placing_ = false;
    } else {
      FIREFLEET_THROW_UNLESS(placement_s_ < arena_.arrival_timeout_s,
                             "the robots did not reach their start cells within arrival.timeout (",
                             arena_.arrival_timeout_s, " s)");
      Tick(start_cells_, placement_s_);
      placement_s_ += dt;
      return true;
    }
  }
  for (;;) {
    if (!in_step_) {
      if (sim_.Done()) return false;
      if (vehicles_.empty()) {
        sim_.Act({});
        continue;
      }
      BeginStep();
    }
    // Steps whose goal is outside the arena cannot end on arrival (a robot drives to the nearest
    // inside point); they end on the timeout.
    if (!AllArrived(targets_) && t_ < arena_.arrival_timeout_s) break;
    EndStep();
  }
  Tick(targets_, t_);
  t_ += dt;
  return true;
}

void TrackedFleet::BeginStep() {
  const int n = size();
  const World& world = sim_.world();
  chooser_.Choose(sim_.Sense(policy_->needs_interval_memory()), *policy_, moves_);
  reachable_ = true;
  const std::vector<Decision>& decisions = sim_.Commit(moves_);
  for (int k = 0; k < n; ++k) {
    targets_[k] = world.Target(k, decisions[k]);
    if (!arena_.CellInside(side_, targets_[k])) {
      ++stats_.goals_outside;
      reachable_ = false;
    }
    const Pose2 at = vehicles_[k]->pose();
    peers_[k] = {k, at, targets_[k], true, {at.x, at.y}, true};
  }
  sharing_ = 0;
  for (int k = 0; k < n; ++k) {
    slots_[k] = SlotGoal(arena_, side_, k, targets_[k], peers_);
    vehicles_[k]->SetGoal(slots_[k]);
    vehicles_[k]->SetParkHeading(SlotHeading(arena_, side_, targets_[k], slots_[k]));
    int here = 0;
    for (int j = 0; j < n; ++j) here += targets_[j] == targets_[k] ? 1 : 0;
    sharing_ = std::max(sharing_, here);
  }
  ++stats_.steps_by_sharing[sharing_];
  t_ = 0.0;
  in_step_ = true;
}

void TrackedFleet::EndStep() {
  bool late = false;
  for (int k = 0; k < size(); ++k) {
    const bool here = Arrived(k, targets_[k]);
    late = late || !here;
    const Pose2 p = vehicles_[k]->pose();
    final_cells_[k] = here ? targets_[k] : arena_.CellOf(side_, {p.x, p.y});
  }
  if (late) {
    ++stats_.arrival_timeouts;
    ++stats_.timeouts_by_sharing[sharing_];
    if (reachable_) ++stats_.reachable_timeouts;
  }
  stats_.sim_time_s += t_;
  stats_.step_time_s.push_back(t_);
  sim_.Apply(final_cells_);
  in_step_ = false;
}

void TrackedFleet::Tick(std::span<const Vec2i> cells, double t) {
  const int n = size();
  for (int k = 0; k < n; ++k) peers_[k].pose = vehicles_[k]->pose();  // last step's poses
  for (int k = 0; k < n; ++k) {
    vehicles_[k]->SetGoal(StepGoal(arena_, side_, cells[k], slots_[k], peers_[k].pose, k, peers_, t));
  }
  for (int k = 0; k < n; ++k) commands_[k] = vehicles_[k]->Tick(peers_);
}

std::vector<Pose2> StagingPoses(const Arena& arena, std::span<const Pose2> starts,
                                double spacing_m, double inset_m) {
  const int n = static_cast<int>(starts.size());
  std::vector<Pose2> staged;
  const auto clear_of = [&](double x, double y, int k) {
    for (const Pose2& p : staged) {
      if (std::hypot(p.x - x, p.y - y) < spacing_m) return false;
    }
    for (int j = k + 1; j < n; ++j) {
      if (std::hypot(starts[j].x - x, starts[j].y - y) < spacing_m) return false;
    }
    return true;
  };
  constexpr double kHeading = std::numbers::pi / 2;
  for (int k = 0; k < n; ++k) {
    if (clear_of(starts[k].x, starts[k].y, k)) {
      staged.push_back({starts[k].x, starts[k].y, kHeading});
      continue;
    }
    double best = std::numeric_limits<double>::infinity();
    Pose2 choice;
    for (int i = 0; arena.x_min + inset_m + spacing_m * i <= arena.x_max - inset_m + 1e-9; ++i) {
      const double x = arena.x_min + inset_m + spacing_m * i;
      for (int j = 0; arena.y_min + inset_m + spacing_m * j <= arena.y_max - inset_m + 1e-9; ++j) {
        const double y = arena.y_min + inset_m + spacing_m * j;
        const double d = std::hypot(x - starts[k].x, y - starts[k].y);
        if (d < best && clear_of(x, y, k)) {
          best = d;
          choice = {x, y, kHeading};
        }
      }
    }
    FIREFLEET_THROW_UNLESS(std::isfinite(best), "no free place to park robot ", k, " of ", n,
                           " before the episode (", spacing_m, " m apart, ", inset_m,
                           " m from the walls)");
    staged.push_back(choice);
  }
  return staged;
}

EpisodeResult RunTrackedEpisode(const WorldConfig& config, std::uint64_t seed, Policy* policy,
                                const TrackedOptions& options, TrackedStats* stats,
                                TrackedTrace* trace, int trace_every) {
  FIREFLEET_THROW_UNLESS(trace_every >= 1, "trace_every must be >= 1, got ", trace_every);
  const int n = config.agents;
  std::vector<std::unique_ptr<Vehicle>> vehicles;
  for (int k = 0; k < n; ++k) {
    VehicleNoise noise = options.noise;
    noise.seed = options.noise.seed + static_cast<std::uint64_t>(k);
    vehicles.push_back(MakeVehicle(options.vehicle, options.arena, k, noise));
  }
  TrackedFleet fleet(config, seed, policy, options.arena, std::move(vehicles));
  fleet.PlaceAtStarts();
  TrackedStats& st = fleet.stats();
  ValidityMonitor monitor(options.arena);
  std::vector<Pose2> truth(n);
  std::vector<Pose2> previous(n);
  for (int k = 0; k < n; ++k) previous[k] = fleet.vehicle(k).true_pose();
  std::int64_t control_steps = 0;
  while (fleet.ControlStep()) {
    for (int k = 0; k < n; ++k) {
      truth[k] = fleet.vehicle(k).true_pose();
      st.distance_m[k] += std::hypot(truth[k].x - previous[k].x, truth[k].y - previous[k].y);
      previous[k] = truth[k];
    }
    monitor.Check(truth, fleet.commands());
    if (trace && control_steps % trace_every == 0) {
      trace->time_s.push_back(st.sim_time_s + fleet.step_time_s());
      trace->poses.push_back(truth);
      trace->tau.push_back(fleet.world().tau());
    }
    ++control_steps;
  }
  st.validity = monitor.validity();
  if (stats) *stats = st;
  return fleet.Result();
}

}  // namespace firefleet::core::robots
