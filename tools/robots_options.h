// Options of the tracked (robot) runs shared by `firefleet sim --arena` and `firefleet
// robots-eval`: the arena file, the vehicle kind and the simulated noise.
#pragma once

#include <cstdint>
#include <string>

#include <boost/program_options.hpp>
#include <nlohmann/json.hpp>

#include "runtime/core/robots/tracked_episode.h"

namespace firefleet::tools {

struct RobotsOptions {
  std::string arena;                 // arena INI file; empty = lattice run (no robots)
  std::string vehicle = "unicycle";  // unicycle | lattice
  double pose_noise_m = 0.0;         // sd of the reported x, y (m)
  double actuation_noise_mps = 0.0;  // sd added to v (m/s); omega: SetActuationNoise
};

// Adds --arena --vehicle --pose-noise --actuation-noise, bound to `out`.
void AddRobotsOptions(boost::program_options::options_description& desc, RobotsOptions& out);

// Loads the arena file and builds the tracked options (noise seeded by `seed`; robot k uses
// seed + k). Throws firefleet::Error for a bad file or value.
core::robots::TrackedOptions MakeTrackedOptions(const RobotsOptions& o, std::uint64_t seed);

// The robot fields of a tracked episode's JSON: sim_time_s, distance_m (per agent),
// min_separation_m (null when no pair was ever checked), collisions, boundary_violations,
// actuator_violations, arrival_timeouts, goals_outside.
void AddTrackedJson(const core::robots::TrackedStats& s, nlohmann::json& j);

}  // namespace firefleet::tools
