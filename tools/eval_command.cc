// firefleet eval: Monte Carlo evaluation over many in-process episodes.
#include <cstdio>
#include <iostream>

#include "runtime/core/check.h"
#include "runtime/core/learning/policy_factory.h"
#include "tools/commands.h"
#include "tools/world_options.h"

namespace firefleet::tools {

int RunEval(int argc, char** argv) {
  CommonOptions o;
  int episodes = 1000;
  int threads = 0;
  bool quiet = false;
  po::options_description desc("eval options");
  AddWorldOptions(desc, o);
  desc.add_options()("episodes,n", po::value(&episodes)->default_value(1000),
                     "episodes (seeds seed .. seed + N - 1)")(
      "threads", po::value(&threads)->default_value(0), "worker threads (0 = one per core)");
  AddQuietOption(desc, quiet);
  po::variables_map vm;
  if (!ParseCommandLine(argc, argv, desc,
                        "usage: firefleet eval [options]\n"
                        "Runs N in-process episodes and reports loss / limited / win fractions.",
                        vm)) {
    return 0;
  }
  FinishWorldOptions(o);
  FIREFLEET_THROW_UNLESS(episodes >= 1, "--episodes must be >= 1, got ", episodes);
  FIREFLEET_THROW_UNLESS(threads >= 0, "--threads must be >= 0, got ", threads);
  core::PolicyFactory factory;
  if (o.world.agents > 0) factory = core::MakePolicyFactory(o.policy, o.model);

  Progress progress("eval", episodes, quiet);
  const core::EvalSummary s =
      core::Evaluate(o.world, factory, static_cast<std::uint64_t>(o.seed), episodes, threads,
                     [&](int done, int total) {
                       (void)total;
                       progress.Update(done);
                     });
  progress.Finish();
  // Lattice cells advanced per second: every model update advances all H x W cells (only those
  // near the fire need random draws).
  const double cells = static_cast<double>(o.world.forest.height) * o.world.forest.width;
  const double agent_steps_per_s = s.wall_s > 0 ? s.agent_steps / s.wall_s : 0.0;
  const double cell_updates_per_s = s.wall_s > 0 ? s.model_updates * cells / s.wall_s : 0.0;

  std::printf("episodes: %d\nagents: %d\npolicy: %s\nloss: %.3f\nlimited: %.3f\nwin: %.3f\n"
              "mean_f: %.4f\nmean_t_final: %.2f\nwall_s: %.3f\nagent_steps_per_s: %.0f\n"
              "cell_updates_per_s: %.0f\n",
              s.episodes, o.world.agents, o.policy.c_str(), s.loss, s.limited, s.win, s.mean_f,
              s.mean_t_final, s.wall_s, agent_steps_per_s, cell_updates_per_s);
  nlohmann::json f = nlohmann::json::array();
  nlohmann::json t = nlohmann::json::array();
  for (const core::EpisodeResult& r : s.results) {
    f.push_back(r.f);
    t.push_back(r.t_final);
  }
  nlohmann::json j = {{"episodes", s.episodes},
                      {"seed", o.seed},
                      {"loss", s.loss},
                      {"limited", s.limited},
                      {"win", s.win},
                      {"mean_f", s.mean_f},
                      {"f", f},
                      {"t_final", t},
                      {"mean_t_final", s.mean_t_final},
                      {"wall_s", s.wall_s},
                      {"agent_steps", s.agent_steps},
                      {"agent_steps_per_s", agent_steps_per_s},
                      {"cell_updates_per_s", cell_updates_per_s},
                      {"model_updates", s.model_updates},
                      {"config", WorldToJson(o)}};
  WriteJson(j, o.json);
  return 0;
}

}  // namespace firefleet::tools
