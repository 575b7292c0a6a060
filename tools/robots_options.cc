#include "tools/robots_options.h"

#include <cmath>

#include "runtime/cli/world_options.h"
#include "runtime/core/check.h"

namespace firefleet::tools {

namespace po = boost::program_options;

void AddRobotsOptions(po::options_description& desc, RobotsOptions& out) {
  desc.add_options()
      ("arena", po::value(&out.arena),
       "arena INI file (deploy/arenas/robotarium.ini): drive every move with robots")
      ("vehicle", po::value(&out.vehicle)->default_value(out.vehicle),
       "with --arena: unicycle | lattice")
      ("pose-noise", po::value(&out.pose_noise_m)->default_value(0.0),
       "with --arena: sd (m) of the measured x and y")
      ("actuation-noise", po::value(&out.actuation_noise_mps)->default_value(0.0),
       "with --arena: sd (m/s) added to v (omega: the same over half the wheel base)");
}

core::robots::TrackedOptions MakeTrackedOptions(const RobotsOptions& o, std::uint64_t seed) {
  FIREFLEET_THROW_UNLESS(!o.arena.empty(), "a tracked run needs --arena FILE");
  FIREFLEET_THROW_UNLESS(o.pose_noise_m >= 0 && std::isfinite(o.pose_noise_m),
                         "--pose-noise must be >= 0, got ", o.pose_noise_m);
  FIREFLEET_THROW_UNLESS(o.actuation_noise_mps >= 0 && std::isfinite(o.actuation_noise_mps),
                         "--actuation-noise must be >= 0, got ", o.actuation_noise_mps);
  core::robots::TrackedOptions t;
  t.arena = core::robots::LoadArenaFile(o.arena);
  t.vehicle = core::robots::ParseVehicleKind(o.vehicle);
  t.noise.pose_xy = o.pose_noise_m;
  core::robots::SetActuationNoise(t.noise, o.actuation_noise_mps, t.arena.vehicle);
  t.noise.seed = seed;
  return t;
}

void AddTrackedJson(const core::robots::TrackedStats& s, nlohmann::json& j) {
  j["sim_time_s"] = s.sim_time_s;
  j["distance_m"] = s.distance_m;
  cli::AddValidityJson(s.validity, j);
  j["arrival_timeouts"] = s.arrival_timeouts;
  j["goals_outside"] = s.goals_outside;
}

}  // namespace firefleet::tools
