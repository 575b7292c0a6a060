// firefleet sim: one episode in-process.
#include <cstdio>
#include <iostream>

#include "runtime/core/learning/policy_factory.h"
#include "tools/commands.h"
#include "tools/world_options.h"

namespace firefleet::tools {

int RunSim(int argc, char** argv) {
  CommonOptions o;
  po::options_description desc("sim options");
  AddWorldOptions(desc, o);
  po::variables_map vm;
  if (!ParseCommandLine(argc, argv, desc,
                        "usage: firefleet sim [options]\n"
                        "Runs one episode in-process and prints its outcome.",
                        vm)) {
    return 0;
  }
  FinishWorldOptions(o);
  std::unique_ptr<core::Policy> policy;
  if (o.world.agents > 0) policy = core::MakePolicy(o.policy, o.model);

  const double start = NowSeconds();
  const core::EpisodeResult r =
      core::RunEpisode(o.world, static_cast<std::uint64_t>(o.seed), policy.get());
  const double wall = NowSeconds() - start;

  const char* outcome = r.f > 0.8 ? "win" : (r.f > 0.2 ? "limited" : "loss");
  std::printf("seed: %llu\nagents: %d\npolicy: %s\nf: %.4f\noutcome: %s\nhealthy: %d\n"
              "on_fire: %d\nburnt: %d\nt_final: %d\ntau_final: %lld\nforest_digest: %s\n",
              static_cast<unsigned long long>(r.seed), o.world.agents, o.policy.c_str(), r.f,
              outcome, r.healthy, r.on_fire, r.burnt, r.t_final,
              static_cast<long long>(r.tau_final), r.forest_digest.c_str());
  nlohmann::json j = ToJson(r);
  j["outcome"] = outcome;
  j["wall_s"] = wall;
  j["config"] = WorldToJson(o);
  WriteJson(j, o.json);
  return 0;
}

}  // namespace firefleet::tools
