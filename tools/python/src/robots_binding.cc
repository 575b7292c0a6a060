// firefleet._core.TrackedFleet: the tracked episode (runtime/core/robots/tracked_episode.h) over
// robots whose poses come from outside, for drivers written in Python (firefleet.robotarium runs
// it inside the Robotarium's own simulator). Each control step the driver hands over the
// measured poses (3 x N: x, y, theta) and gets the commands (2 x N: v, omega) to apply; the
// brains, the slot rule, the controller and the barrier certificate are the C++ ones.
#include "tools/python/src/robots_binding.h"

#include <memory>
#include <string>
#include <vector>

#include <boost/program_options.hpp>

#include "runtime/cli/world_options.h"
#include "runtime/core/check.h"
#include "runtime/core/learning/policy_factory.h"
#include "runtime/core/robots/arena.h"
#include "runtime/core/robots/fleet.h"
#include "runtime/core/robots/tracked_episode.h"
#include "runtime/core/robots/vehicle.h"
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

namespace firefleet::python {
namespace {

namespace po = boost::program_options;
namespace robots = core::robots;
template <typename T>
using Array = py::array_t<T, py::array::c_style | py::array::forcecast>;

// The counters of a ValidityMonitor (min_separation_m None when no pair was checked).
py::dict ValidityDict(const robots::Validity& v) {
  py::dict d;
  d["control_steps"] = v.steps;
  d["collisions"] = v.collisions;
  d["boundary_violations"] = v.boundary_violations;
  d["actuator_violations"] = v.actuator_violations;
  d["body_outside_violations"] = v.body_outside_violations;
  d["min_separation_m"] =
      std::isfinite(v.min_separation_m) ? py::object(py::float_(v.min_separation_m)) : py::none();
  return d;
}

class PyTrackedFleet {
 public:
  // `args`: the world options of `firefleet sim` (--agents, --forest, --policy, --model, --seed,
  // ...) plus --arena FILE (empty: the built-in Robotarium arena).
  explicit PyTrackedFleet(const std::vector<std::string>& args) {
    po::options_description desc;
    cli::AddWorldOptions(desc, options_);
    std::string arena_file;
    desc.add_options()("arena", po::value(&arena_file), "arena INI file");
    try {
      cli::ParseArgs(args, desc);
    } catch (const po::error& e) {
      throw Error(e.what());
    }
    cli::FinishWorldOptions(options_);
    if (!arena_file.empty()) arena_ = robots::LoadArenaFile(arena_file);
    const int n = options_.world.agents;
    if (n > 0) policy_ = core::MakeOnboardPolicy(options_.policy, options_.model);
    std::vector<std::unique_ptr<robots::Vehicle>> vehicles;
    for (int k = 0; k < n; ++k) {
      auto plant = std::make_unique<robots::ExternalPlant>();
      plants_.push_back(plant.get());
      vehicles.push_back(robots::MakeUnicycleVehicle(arena_, k, std::move(plant)));
    }
    fleet_ = std::make_unique<robots::TrackedFleet>(options_.world,
                                                    static_cast<std::uint64_t>(options_.seed),
                                                    policy_.get(), arena_, std::move(vehicles));
    monitor_ = std::make_unique<robots::ValidityMonitor>(arena_);
  }

  int agents() const { return fleet_->size(); }

  // Poses as a 3 x N array (rows x, y, theta), the Robotarium's layout.
  static Array<double> PoseArray(const std::vector<robots::Pose2>& poses) {
    Array<double> out({3, static_cast<int>(poses.size())});
    auto a = out.mutable_unchecked<2>();
    for (size_t k = 0; k < poses.size(); ++k) {
      a(0, k) = poses[k].x;
      a(1, k) = poses[k].y;
      a(2, k) = poses[k].theta;
    }
    return out;
  }

  Array<double> StartPoses() const { return PoseArray(fleet_->start_poses()); }
  Array<double> Staging() const { return PoseArray(robots::StagingPoses(arena_, fleet_->start_poses())); }

  // One control step from the measured poses; None once the episode has ended.
  py::object ControlStep(const Array<double>& poses) {
    const int n = agents();
    FIREFLEET_THROW_UNLESS(poses.ndim() == 2 && poses.shape(0) == 3 && poses.shape(1) == n,
                           "poses must have shape (3, ", n, ")");
    auto p = poses.unchecked<2>();
    measured_.resize(n);
    for (int k = 0; k < n; ++k) {
      measured_[k] = {p(0, k), p(1, k), p(2, k)};
      FIREFLEET_THROW_UNLESS(std::isfinite(measured_[k].x) && std::isfinite(measured_[k].y) &&
                                 std::isfinite(measured_[k].theta),
                             "the pose of robot ", k, " is not finite");
      plants_[k]->SetMeasured(measured_[k]);
    }
    if (!fleet_->ControlStep()) return py::none();
    const std::vector<robots::VelocityCommand>& c = fleet_->commands();
    monitor_->Check(measured_, c);
    Array<double> out({2, n});
    auto a = out.mutable_unchecked<2>();
    for (int k = 0; k < n; ++k) {
      a(0, k) = c[k].v;
      a(1, k) = c[k].omega;
    }
    return out;
  }

  py::dict Stats() const {
    const robots::TrackedStats& s = fleet_->stats();
    const robots::Validity& v = monitor_->validity();
    py::dict d;
    d["episode_time_s"] = s.sim_time_s;
    d["placement_time_s"] = fleet_->placement_time_s();
    d["lattice_steps"] = s.step_time_s.size();
    d["arrival_timeouts"] = s.arrival_timeouts;
    d["reachable_timeouts"] = s.reachable_timeouts;
    d["goals_outside"] = s.goals_outside;
    d["firefleet_validity"] = ValidityDict(v);
    return d;
  }

  // The arena's values that the Robotarium's simulator fixes (its class constants), for the
  // driver to compare.
  py::dict ArenaDict() const {
    py::dict d;
    d["bounds"] = py::make_tuple(arena_.x_min, arena_.x_max, arena_.y_min, arena_.y_max);
    d["control_period"] = arena_.vehicle.control_period_s;
    d["max_linear"] = arena_.vehicle.max_linear_mps;
    d["wheel_radius"] = arena_.vehicle.wheel_radius_m;
    d["base_length"] = arena_.vehicle.base_length_m;
    d["diameter"] = arena_.vehicle.diameter_m;
    d["collision_diameter"] = arena_.safety.collision_diameter_m;
    d["collision_offset"] = arena_.safety.collision_offset_m;
    d["cell_size"] = arena_.cell_size_m;
    d["rotation_rad"] = arena_.rotation_rad;
    return d;
  }

  py::tuple CellCentre(int x, int y) const {
    const core::Vec2d c = arena_.CellCentre(options_.world.forest.height, {x, y});
    return py::make_tuple(c.x, c.y);
  }

  Array<std::uint8_t> Lattice() const {
    const core::Forest& f = fleet_->world().forest();
    Array<std::uint8_t> out({f.height(), f.width()});
    const std::vector<core::Tree>& cells = f.cells();
    for (size_t c = 0; c < cells.size(); ++c) {
      out.mutable_data()[c] = static_cast<std::uint8_t>(cells[c]);
    }
    return out;
  }

  py::dict Config() const {
    return py::module_::import("json").attr("loads")(cli::WorldToJson(options_).dump());
  }

  robots::TrackedFleet& fleet() { return *fleet_; }
  const robots::TrackedFleet& fleet() const { return *fleet_; }
  const core::WorldConfig& world_config() const { return options_.world; }

 private:
  cli::CommonOptions options_;
  robots::Arena arena_;
  std::unique_ptr<core::Policy> policy_;
  std::vector<robots::ExternalPlant*> plants_;  // owned by the fleet's vehicles
  std::unique_ptr<robots::TrackedFleet> fleet_;
  std::unique_ptr<robots::ValidityMonitor> monitor_;
  std::vector<robots::Pose2> measured_;
};

}  // namespace

// ValidityMonitor over poses and commands given as the Robotarium's arrays.
class PyValidityMonitor {
 public:
  explicit PyValidityMonitor(const std::string& arena_file)
      : arena_(arena_file.empty() ? robots::Arena{} : robots::LoadArenaFile(arena_file)),
        monitor_(arena_) {}

  void Check(const Array<double>& poses, const Array<double>& commands) {
    FIREFLEET_THROW_UNLESS(poses.ndim() == 2 && poses.shape(0) == 3, "poses must have shape (3, N)");
    const auto n = poses.shape(1);
    FIREFLEET_THROW_UNLESS(commands.ndim() == 2 && commands.shape(0) == 2 && commands.shape(1) == n,
                           "commands must have shape (2, ", n, ")");
    auto p = poses.unchecked<2>();
    auto c = commands.unchecked<2>();
    poses_.resize(n);
    commands_.resize(n);
    for (py::ssize_t k = 0; k < n; ++k) {
      poses_[k] = {p(0, k), p(1, k), p(2, k)};
      commands_[k] = {c(0, k), c(1, k)};
    }
    monitor_.Check(poses_, commands_);
  }

  py::dict Counts() const { return ValidityDict(monitor_.validity()); }

 private:
  robots::Arena arena_;
  robots::ValidityMonitor monitor_;
  std::vector<robots::Pose2> poses_;
  std::vector<robots::VelocityCommand> commands_;
};

void BindRobots(py::module_& m, py::dict (*result_dict)(const core::EpisodeResult&)) {
  py::class_<PyValidityMonitor>(m, "ValidityMonitor")
      .def(py::init<const std::string&>(), py::arg("arena_file") = "")
      .def("check", &PyValidityMonitor::Check, py::arg("poses"), py::arg("commands"))
      .def("counts", &PyValidityMonitor::Counts);
  py::class_<PyTrackedFleet>(m, "TrackedFleet")
      .def(py::init<const std::vector<std::string>&>(), py::arg("args"))
      .def_property_readonly("agents", &PyTrackedFleet::agents)
      .def("start_poses", &PyTrackedFleet::StartPoses)
      .def("staging_poses", &PyTrackedFleet::Staging)
      .def("drive_to_starts", [](PyTrackedFleet& f) { f.fleet().DriveToStarts(); })
      .def_property_readonly("placing", [](const PyTrackedFleet& f) { return f.fleet().placing(); })
      .def("control_step", &PyTrackedFleet::ControlStep, py::arg("poses"))
      .def("stats", &PyTrackedFleet::Stats)
      .def("arena", &PyTrackedFleet::ArenaDict)
      .def("cell_centre", &PyTrackedFleet::CellCentre, py::arg("x"), py::arg("y"))
      .def("lattice", &PyTrackedFleet::Lattice)
      .def("positions",
           [](const PyTrackedFleet& f) {
             const core::World& w = f.fleet().world();
             std::vector<std::pair<int, int>> out;
             for (int k = 0; k < f.agents(); ++k) out.emplace_back(w.pose(k).x, w.pose(k).y);
             return out;
           })
      .def("station",
           [](const PyTrackedFleet& f) {
             const core::Vec2i s = f.world_config().station;
             return py::make_tuple(s.x, s.y);
           })
      .def("clock",
           [](const PyTrackedFleet& f) {
             const core::World& w = f.fleet().world();
             return py::make_tuple(w.t(), w.tau());
           })
      .def("healthy_fraction",
           [](const PyTrackedFleet& f) { return f.fleet().Result().f; })
      .def("config", &PyTrackedFleet::Config)
      .def("result", [result_dict](const PyTrackedFleet& f) {
        return result_dict(f.fleet().Result());
      });
}

}  // namespace firefleet::python
