// firefleet sim: one episode in-process.
#include <cstdio>
#include <iostream>

#include "runtime/cli/outcome.h"
#include "runtime/core/learning/policy_factory.h"
#include "runtime/core/robots/tracked_episode.h"
#include "tools/commands.h"
#include "tools/robots_options.h"
#include "tools/world_options.h"

namespace firefleet::tools {

int RunSim(int argc, char** argv) {
  CommonOptions o;
  RobotsOptions robots;
  po::options_description desc("sim options");
  AddWorldOptions(desc, o);
  AddRobotsOptions(desc, robots);
  po::variables_map vm;
  if (!ParseCommandLine(argc, argv, desc,
                        "usage: firefleet sim [options]\n"
                        "Runs one episode in-process and prints its outcome. With --arena the\n"
                        "moves are driven by simulated robots (docs/robots.md).",
                        vm)) {
    return 0;
  }
  FinishWorldOptions(o);
  const bool with_robots = !robots.arena.empty();
  std::unique_ptr<core::Policy> policy;
  if (o.world.agents > 0) {
    policy = with_robots ? core::MakeOnboardPolicy(o.policy, o.model)
                         : core::MakePolicy(o.policy, o.model);
  }

  const double start = NowSeconds();
  const auto seed = static_cast<std::uint64_t>(o.seed);
  core::robots::TrackedStats tracked;
  const core::EpisodeResult r =
      with_robots ? core::robots::RunTrackedEpisode(o.world, seed, policy.get(),
                                                    MakeTrackedOptions(robots, seed), &tracked)
                  : core::RunEpisode(o.world, seed, policy.get());
  const double wall = NowSeconds() - start;

  const char* outcome = OutcomeName(r.f);
  std::printf("seed: %llu\nagents: %d\npolicy: %s\nf: %.4f\noutcome: %s\nhealthy: %d\n"
              "on_fire: %d\nburnt: %d\nt_final: %d\ntau_final: %lld\nforest_digest: %s\n",
              static_cast<unsigned long long>(r.seed), o.world.agents, o.policy.c_str(), r.f,
              outcome, r.healthy, r.on_fire, r.burnt, r.t_final,
              static_cast<long long>(r.tau_final), r.forest_digest.c_str());
  nlohmann::json j = ToJson(r);
  if (with_robots) {
    const core::robots::Validity& v = tracked.validity;
    std::printf("sim_time_s: %.2f\nmin_separation_m: %.4f\ncollisions: %lld\n"
                "boundary_violations: %lld\nactuator_violations: %lld\narrival_timeouts: %lld\n",
                tracked.sim_time_s, v.min_separation_m, static_cast<long long>(v.collisions),
                static_cast<long long>(v.boundary_violations),
                static_cast<long long>(v.actuator_violations),
                static_cast<long long>(tracked.arrival_timeouts));
    AddTrackedJson(tracked, j);
    j["arena"] = robots.arena;
    j["vehicle"] = robots.vehicle;
  }
  j["outcome"] = outcome;
  j["wall_s"] = wall;
  j["config"] = WorldToJson(o);
  WriteJson(j, o.json);
  return 0;
}

}  // namespace firefleet::tools
