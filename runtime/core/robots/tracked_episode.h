// The in-process tracked episode: the lattice episode of simulator.h, but every step's moves are
// driven by simulated robots in an arena, all stepped together at the control period, and the
// world takes each agent's cell from its pose (as fire_server --poses tracked does). Noise-free,
// it ends with the forest digest of RunEpisode: the robots only take time.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "runtime/core/policy.h"
#include "runtime/core/robots/arena.h"
#include "runtime/core/robots/fleet.h"
#include "runtime/core/robots/vehicle.h"
#include "runtime/core/simulator.h"

namespace firefleet::core::robots {

struct TrackedOptions {
  Arena arena;
  VehicleKind vehicle = VehicleKind::kUnicycle;
  VehicleNoise noise;  // per robot k the seed is noise.seed + k
};

struct TrackedStats {
  double sim_time_s = 0.0;              // simulated robot time of the episode
  std::vector<double> distance_m;       // driven, per agent
  Validity validity;                    // collisions, boundary, actuator, min separation
  std::int64_t arrival_timeouts = 0;    // steps that ended on the timeout, not on arrival
  std::int64_t goals_outside = 0;       // commanded cells a robot cannot reach (not CellInside)
  // Timed-out steps in which every commanded cell was reachable (CellInside): the timeouts the
  // robots themselves caused.
  std::int64_t reachable_timeouts = 0;
  std::vector<double> step_time_s;      // simulated time of each step
  // steps_by_sharing[m]: steps whose most crowded commanded cell held m robots (size agents+1).
  std::vector<std::int64_t> steps_by_sharing;
  // Timed-out steps by the same m (size agents + 1).
  std::vector<std::int64_t> timeouts_by_sharing;
};

// Per control step poses, for pictures (the projector view).
struct TrackedTrace {
  std::vector<double> time_s;
  std::vector<std::vector<Pose2>> poses;  // poses[i][k]
  std::vector<std::int64_t> tau;          // the lattice step in progress at sample i
};

// The lattice episode driven by one vehicle per agent, one control step at a time: the loop of
// RunTrackedEpisode, whose vehicles may run over any plant. With simulated plants the caller
// only steps it; over an outside simulator or testbed (the Robotarium: its get_poses() and
// set_velocities()) the caller feeds each robot's measured pose to its plant before every
// ControlStep and sends commands() out after it (ExternalPlant).
class TrackedFleet {
 public:
  // vehicles[k] drives agent k (one per agent). Throws firefleet::Error for a forest that is not
  // square or does not fit the arena, or a start cell outside the arena.
  TrackedFleet(const WorldConfig& config, std::uint64_t seed, Policy* policy, const Arena& arena,
               std::vector<std::unique_ptr<Vehicle>> vehicles);

  // Where each robot starts (its start cell's slot, facing pi/2: robots a cell apart facing
  // each other would already be closer than the collision check).
  const std::vector<Pose2>& start_poses() const { return start_poses_; }
  // Places every vehicle at its start pose (Vehicle::Reset): simulated plants.
  void PlaceAtStarts();
  // Robots that start elsewhere (a testbed that parked them apart) first drive to their start
  // slots: the control steps until every robot has arrived in its start cell are placement
  // (placement_time_s()), before the first lattice step. Call before the first ControlStep.
  void DriveToStarts();

  // One control step: ends the lattice step in progress when every robot has arrived (or on
  // the arrival timeout) and starts the next; then every robot's goal (StepGoal) and command
  // (Vehicle::Tick, which applies it to its plant). Returns false, computing nothing, once the
  // episode has ended. Throws firefleet::Error when placement does not end within the arrival
  // timeout.
  bool ControlStep();
  // The commands of the last ControlStep (agent order).
  const std::vector<VelocityCommand>& commands() const { return commands_; }
  const Vehicle& vehicle(int k) const { return *vehicles_[k]; }
  int size() const { return static_cast<int>(vehicles_.size()); }
  bool placing() const { return placing_; }
  double placement_time_s() const { return placement_s_; }
  // The simulated time of the running lattice step (s).
  double step_time_s() const { return t_; }
  // Sim time, timeouts, goals outside, step times and sharing; distance_m and validity are the
  // caller's (RunTrackedEpisode fills them from the true poses).
  const TrackedStats& stats() const { return stats_; }
  TrackedStats& stats() { return stats_; }
  const World& world() const { return sim_.world(); }
  EpisodeResult Result() const { return sim_.Result(); }

 private:
  bool Arrived(int k, Vec2i cell) const;
  bool AllArrived(std::span<const Vec2i> cells) const;
  void BeginStep();
  void EndStep();
  void Tick(std::span<const Vec2i> cells, double t);

  Arena arena_;
  int side_;
  Policy* policy_;
  Simulation sim_;
  std::vector<std::unique_ptr<Vehicle>> vehicles_;
  std::vector<Pose2> start_poses_;
  std::vector<Vec2i> start_cells_;
  std::vector<PeerPose> peers_;
  std::vector<Vec2i> targets_;
  std::vector<Vec2d> slots_;
  std::vector<Vec2i> final_cells_;
  std::vector<VelocityCommand> commands_;
  MoveChooser chooser_;
  std::vector<Move> moves_;
  TrackedStats stats_;
  bool placing_ = false;
  double placement_s_ = 0.0;
  bool in_step_ = false;
  bool reachable_ = true;
  int sharing_ = 0;
  double t_ = 0.0;
};

// Where a testbed that drives robots onto its floor by itself (the Robotarium's initialisation,
// whose barrier keeps ~0.25 m between points 0.05 m ahead of the robots) should park them before
// the episode: in id order, robot k's start pose when it lies at least `spacing_m` from every
// point already chosen and from the start of every robot j > k; otherwise the nearest free
// point (ties: the first in x-major order) of the grid x_min + inset + spacing * i, y_min + inset +
// spacing * j inside the bounds shrunk by `inset_m` with the same clearances. Heading pi/2. The
// fleet then drives from there to its starts (TrackedFleet::DriveToStarts). Throws
// firefleet::Error when the grid has no free point left.
inline constexpr double kStagingSpacingM = 0.5;
inline constexpr double kStagingInsetM = 0.25;
std::vector<Pose2> StagingPoses(const Arena& arena, std::span<const Pose2> starts,
                                double spacing_m = kStagingSpacingM,
                                double inset_m = kStagingInsetM);

// Runs one tracked episode (simulated vehicles of options.vehicle, placed at their starts).
// Throws firefleet::Error when the arena does not fit the forest or a start cell lies outside the
// arena. `trace` (optional) gets every `trace_every`-th control step.
EpisodeResult RunTrackedEpisode(const WorldConfig& config, std::uint64_t seed, Policy* policy,
                                const TrackedOptions& options, TrackedStats* stats,
                                TrackedTrace* trace = nullptr, int trace_every = 1);

}  // namespace firefleet::core::robots
