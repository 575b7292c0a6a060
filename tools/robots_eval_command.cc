// firefleet robots-eval: the figures of docs/robots.md. N tracked episodes (robots driving every
// move in an arena), with the simulated time a lattice step takes, distance driven, separation,
// timeouts and the Robotarium's validity counters, beside the lattice episode's digest.
#include <algorithm>
#include <cstdio>
#include <vector>

#include "runtime/core/check.h"
#include "runtime/core/learning/policy_factory.h"
#include "runtime/core/robots/tracked_episode.h"
#include "tools/commands.h"
#include "tools/robots_options.h"
#include "tools/world_options.h"

namespace firefleet::tools {
namespace {

// The q-quantile (0..1) of `v` by nearest rank; 0 when empty. Sorts v.
double Quantile(std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto i = static_cast<size_t>(std::min<double>(v.size() - 1, q * v.size()));
  return v[i];
}

}  // namespace

int RunRobotsEval(int argc, char** argv) {
  CommonOptions o;
  RobotsOptions robots;
  int episodes = 200;
  bool quiet = false;
  po::options_description desc("robots-eval options");
  AddWorldOptions(desc, o);
  AddRobotsOptions(desc, robots);
  desc.add_options()("episodes,n", po::value(&episodes)->default_value(200),
                     "episodes (seeds seed .. seed + N - 1)");
  AddQuietOption(desc, quiet);
  po::variables_map vm;
  if (!ParseCommandLine(argc, argv, desc,
                        "usage: firefleet robots-eval --arena FILE [options]\n"
                        "Runs N tracked episodes and reports step times, distance, separation,\n"
                        "timeouts and validity counters (docs/robots.md).",
                        vm)) {
    return 0;
  }
  FinishWorldOptions(o);
  FIREFLEET_THROW_UNLESS(episodes >= 1, "--episodes must be >= 1, got ", episodes);
  FIREFLEET_THROW_UNLESS(o.world.agents > 0, "robots-eval needs agents");
  std::unique_ptr<core::Policy> policy = core::MakeOnboardPolicy(o.policy, o.model);

  std::vector<double> step_times;
  std::vector<double> episode_times;
  double sim_time = 0.0;
  double distance = 0.0;  // per agent, summed over episodes
  double min_separation = std::numeric_limits<double>::infinity();
  long long collisions = 0, boundary = 0, actuator = 0, timeouts = 0, outside = 0, steps = 0;
  int episodes_with_timeout = 0;
  int digest_matches = 0;
  int reachable_episodes = 0;  // episodes in which no commanded cell was outside the arena
  int reachable_matches = 0;
  long long reachable_timeouts = 0;
  std::vector<long long> by_sharing(o.world.agents + 1, 0);
  std::vector<long long> timeouts_by_sharing(o.world.agents + 1, 0);
  Progress progress("robots-eval", episodes, quiet);
  const double start = NowSeconds();
  for (int e = 0; e < episodes; ++e) {
    const auto seed = static_cast<std::uint64_t>(o.seed + e);
    core::robots::TrackedStats s;
    const core::EpisodeResult r = core::robots::RunTrackedEpisode(
        o.world, seed, policy.get(), MakeTrackedOptions(robots, seed), &s);
    const core::EpisodeResult lattice = core::RunEpisode(o.world, seed, policy.get());
    digest_matches += r.forest_digest == lattice.forest_digest ? 1 : 0;
    if (s.goals_outside == 0) {
      ++reachable_episodes;
      reachable_matches += r.forest_digest == lattice.forest_digest ? 1 : 0;
    }
    reachable_timeouts += s.reachable_timeouts;
    step_times.insert(step_times.end(), s.step_time_s.begin(), s.step_time_s.end());
    episode_times.push_back(s.sim_time_s);
    sim_time += s.sim_time_s;
    for (const double d : s.distance_m) distance += d / o.world.agents;
    min_separation = std::min(min_separation, s.validity.min_separation_m);
    collisions += s.validity.collisions;
    boundary += s.validity.boundary_violations;
    actuator += s.validity.actuator_violations;
    timeouts += s.arrival_timeouts;
    outside += s.goals_outside;
    steps += static_cast<long long>(s.step_time_s.size());
    episodes_with_timeout += s.arrival_timeouts > 0 ? 1 : 0;
    for (int m = 0; m <= o.world.agents; ++m) {
      by_sharing[m] += s.steps_by_sharing[m];
      timeouts_by_sharing[m] += s.timeouts_by_sharing[m];
    }
    progress.Update(e + 1);
  }
  progress.Finish();
  const double wall = NowSeconds() - start;
  const double mean_step = steps > 0 ? sim_time / steps : 0.0;
  const double steps_per_min = sim_time > 0 ? steps / (sim_time / 60.0) : 0.0;
  const double median_step = Quantile(step_times, 0.5);
  const double p95_step = Quantile(step_times, 0.95);
  const double max_step = step_times.empty() ? 0.0 : step_times.back();
  const double median_episode = Quantile(episode_times, 0.5);

  std::printf("episodes: %d\npolicy: %s\nvehicle: %s\nsteps: %lld\n"
              "step_time_s: median %.3f p95 %.3f mean %.3f max %.3f\n"
              "steps_per_sim_minute: %.1f\nepisode_sim_time_s: median %.1f\n"
              "distance_m_per_agent_episode: %.3f\nmin_separation_m: %.4f\n"
              "arrival_timeouts: %lld (in %d episodes)\ngoals_outside: %lld\n"
              "collisions: %lld\nboundary_violations: %lld\nactuator_violations: %lld\n"
              "reachable_timeouts: %lld\ndigest_matches: %d / %d\n"
              "digest_matches_without_goals_outside: %d / %d\n",
              episodes, o.policy.c_str(), robots.vehicle.c_str(), steps, median_step, p95_step,
              mean_step, max_step, steps_per_min, median_episode, distance / episodes,
              min_separation, timeouts, episodes_with_timeout, outside, collisions, boundary,
              actuator, reachable_timeouts, digest_matches, episodes, reachable_matches,
              reachable_episodes);
  for (int m = 2; m <= o.world.agents; ++m) {
    std::printf("steps with %d robots in one cell: %lld (timed out: %lld)\n", m, by_sharing[m],
                timeouts_by_sharing[m]);
  }
  std::printf("wall_s: %.2f\n", wall);
  nlohmann::json j = {{"episodes", episodes},
                      {"seed", o.seed},
                      {"vehicle", robots.vehicle},
                      {"arena", robots.arena},
                      {"steps", steps},
                      {"step_time_median_s", median_step},
                      {"step_time_p95_s", p95_step},
                      {"step_time_mean_s", mean_step},
                      {"step_time_max_s", max_step},
                      {"steps_per_sim_minute", steps_per_min},
                      {"episode_sim_time_median_s", median_episode},
                      {"distance_m_per_agent_episode", distance / episodes},
                      {"min_separation_m", min_separation},
                      {"arrival_timeouts", timeouts},
                      {"episodes_with_timeout", episodes_with_timeout},
                      {"goals_outside", outside},
                      {"collisions", collisions},
                      {"boundary_violations", boundary},
                      {"actuator_violations", actuator},
                      {"reachable_timeouts", reachable_timeouts},
                      {"digest_matches", digest_matches},
                      {"episodes_without_goals_outside", reachable_episodes},
                      {"digest_matches_without_goals_outside", reachable_matches},
                      {"steps_by_sharing", by_sharing},
                      {"timeouts_by_sharing", timeouts_by_sharing},
                      {"wall_s", wall},
                      {"config", WorldToJson(o)}};
  WriteJson(j, o.json);
  return 0;
}

}  // namespace firefleet::tools
