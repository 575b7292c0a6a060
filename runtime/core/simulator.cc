#include "runtime/core/simulator.h"

#include "runtime/core/check.h"

namespace firefleet::core {

EpisodeResult ResultOf(const World& world, std::uint64_t seed) {
  const Forest& forest = world.forest();
  EpisodeResult r;
  r.seed = seed;
  r.f = forest.HealthyFraction();
  r.healthy = forest.healthy();
  r.on_fire = forest.on_fire();
  r.burnt = forest.burnt();
  r.t_final = forest.t();
  r.tau_final = world.tau();
  r.drops = world.drops();
  r.truncated = world.Truncated();
  r.forest_digest = forest.DigestHex();
  r.burnt_centroid = BurntCentroid(forest);
  return r;
}

Simulation::Simulation(const WorldConfig& config, std::uint64_t seed)
    : seed_(seed), world_(config, seed) {
  brains_.reserve(config.agents);
  const Frame frame = config.AllowedFrame();
  for (int k = 0; k < config.agents; ++k) {
    brains_.emplace_back(k, config.capacity, config.refill, config.u_limit, frame);
  }
  obs_.resize(config.agents);
  beacons_.resize(config.agents);
  decisions_.resize(config.agents);
}

const std::vector<Observation>& Simulation::Sense(bool interval_memory) {
  const int n = world_.num_agents();
  for (int k = 0; k < n; ++k) beacons_[k] = {k, world_.pose(k)};
  NearestAgents(beacons_, nearest_scratch_, nearest_);
  // The interval memory keeps only beacons within u_limit + 1 cells (Chebyshev) of the agent, so
  // large fleets hand each brain just those, found on a grid: O(agents nearby) per agent instead
  // of O(agents). At the start of an interval the brain forgets and reads no beacon.
  const int reach = world_.config().u_limit + 1;
  const bool memory_step = interval_memory && world_.tau() % world_.config().u_limit != 0;
  const bool use_grid = memory_step && n > 32;
  if (use_grid) memory_grid_.Build(beacons_, reach + 1);
  // The wind every agent was told with the world's options (Observation::wind).
  const ForestParams& fp = world_.config().forest;
  const Vec2d wind = WindVector(fp.wind_speed, fp.wind_direction);
  for (int k = 0; k < n; ++k) {
    Observation& o = obs_[k];
    o.id = k;
    o.p = world_.pose(k);
    world_.CameraInto(k, o.image);
    o.q_fire = world_.q_fire();
    o.wind = wind;
    o.nearest = nearest_[k];
    o.tau = world_.tau();
    o.treated = 0;
    if (!interval_memory) {
      brains_[k].SenseInPlace(o);
    } else if (use_grid) {
      near_.clear();
      memory_grid_.ForEachNear(o.p, reach, [&](int i) { near_.push_back(beacons_[i]); });
      brains_[k].SenseInPlace(o, near_);
    } else {
      brains_[k].SenseInPlace(o, beacons_);
    }
  }
  return obs_;
}

bool Simulation::Act(std::span<const Move> moves) {
  Commit(moves);
  return Apply({});
}

const std::vector<Decision>& Simulation::Commit(std::span<const Move> moves) {
  FIREFLEET_THROW_UNLESS(moves.size() == brains_.size(), "simulation: ", moves.size(),
                         " moves for ", brains_.size(), " agents");
  for (size_t k = 0; k < brains_.size(); ++k) {
    decisions_[k] = brains_[k].Commit(obs_[k], moves[k]);
  }
  return decisions_;
}

bool Simulation::Apply(std::span<const Vec2i> final_cells) {
  const bool updated =
      final_cells.empty() ? world_.Step(decisions_) : world_.Step(decisions_, final_cells);
  // The in-process base station grants every refill at once: the agent re-enters full.
  for (AgentBrain& b : brains_) {
    if (b.needs_refill()) b.Refill();
  }
  return updated;
}

void MoveChooser::Choose(std::span<const Observation> obs, Policy& policy,
                         std::vector<Move>& moves) {
  moves.resize(obs.size());
  bool all_active = true;
  for (const Observation& o : obs) all_active = all_active && o.memory;
  all_active = all_active || policy.reads_world();  // it decides the approach too
  if (all_active) {  // the common case once the team has reached the fire: no copies
    if (!obs.empty()) policy.Act(obs, moves);
    return;
  }
  active_.clear();
  active_index_.clear();
  for (size_t k = 0; k < obs.size(); ++k) {
    if (obs[k].memory) {
      active_.push_back(obs[k]);
      active_index_.push_back(static_cast<int>(k));
    } else {
      moves[k] = ApproachMove(obs[k].p, obs[k].q_fire);
    }
  }
  if (active_.empty()) return;
  active_moves_.resize(active_.size());
  policy.Act(active_, active_moves_);
  for (size_t i = 0; i < active_.size(); ++i) moves[active_index_[i]] = active_moves_[i];
}

EpisodeResult RunEpisode(const WorldConfig& config, std::uint64_t seed, Policy* policy,
                         EpisodeTrace* trace) {
  FIREFLEET_THROW_UNLESS(config.agents == 0 || policy != nullptr,
                         "an episode with agents needs a policy");
  Simulation sim(config, seed);
  if (trace) {
    trace->height = config.forest.height;
    trace->width = config.forest.width;
    trace->station = config.station;
    trace->frames.assign(1, sim.world().forest().cells());
    trace->poses.assign(1, {sim.world().poses().begin(), sim.world().poses().end()});
  }
  if (config.agents == 0) {
    // No UAVs: only the forest evolves (the clock still counts u_limit steps per update).
    static const std::vector<Move> kNone;
    while (!sim.Done()) {
      sim.Act(kNone);
      if (trace && sim.world().tau() % config.u_limit == 0) {
        trace->frames.push_back(sim.world().forest().cells());
      }
    }
    return sim.Result();
  }
  MoveChooser chooser;
  std::vector<Move> moves;
  const bool reads_world = policy->reads_world();
  while (!sim.Done()) {
    const std::vector<Observation>& obs = sim.Sense(policy->needs_interval_memory());
    if (reads_world) policy->SeeWorld(sim.world());
    chooser.Choose(obs, *policy, moves);
    const bool updated = sim.Act(moves);
    if (trace) {
      trace->poses.emplace_back(sim.world().poses().begin(), sim.world().poses().end());
      if (updated) trace->frames.push_back(sim.world().forest().cells());
    }
  }
  return sim.Result();
}

}  // namespace firefleet::core
