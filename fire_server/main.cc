// fire_server: the world process (see fire_server.h).
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "fire_server/fire_server.h"
#include "runtime/cli/log.h"
#include "runtime/cli/node_command_lines.h"
#include "runtime/core/check.h"
#include "runtime/core/robots/arena.h"
#include "runtime/dds/dds_options.h"
#include "runtime/dds/stop_signal.h"
#include "runtime/events/event_log.h"

namespace {

namespace po = boost::program_options;
namespace cli = firefleet::cli;
using firefleet::fire_server::FireServer;
using firefleet::fire_server::FireServerOptions;

int Main(int argc, char** argv) {
  firefleet::cli::FireServerCommandLine c;
  po::options_description desc("fire_server options");
  firefleet::cli::AddOptions(desc, c);
  po::variables_map vm;
  if (!firefleet::cli::ParseCommandLine(
          argc, argv, desc,
          "usage: fire_server [options]\n"
          "The world: forest, clock and true poses; steps the episode with the uav_agent\n"
          "processes over DDS and writes the results (--json).",
          vm)) {
    return 0;
  }
  cli::SetLogLevel(cli::ParseLogLevel(c.log_level));
  firefleet::cli::CommonOptions& world = c.world;
  firefleet::cli::FinishWorldOptions(world);
  FireServerOptions o;
  o.world = world.world;
  o.world_match = firefleet::cli::MatchText(world);
  o.seed = static_cast<std::uint64_t>(world.seed);
  o.dds = c.dds;
  o.episodes = c.episodes;
  o.radio_wait_ms = c.radio_wait_ms;
  o.tau_period_ms = c.tau_period_ms;
  o.command_timeout_ms = c.command_timeout_ms;
  o.agent_timeout_ms = c.agent_timeout_ms;
  o.join_timeout_ms = c.join_timeout_ms;
  o.checkpoint = c.checkpoint;
  o.events = c.events;
  o.progress = c.progress;
  o.wait_viewers = c.wait_viewers;
  o.radio = firefleet::dds::ParseRadio(c.radio);
  if (c.poses != "lattice" && c.poses != "tracked") {
    throw firefleet::Error("unknown --poses '" + c.poses + "' (expected lattice or tracked)");
  }
  o.tracked = c.poses == "tracked";
  if (o.tracked && c.arena.empty()) throw firefleet::Error("--poses tracked needs --arena FILE");
  if (!c.arena.empty()) {
    o.arena = firefleet::core::robots::LoadArenaFile(c.arena);
    if (c.arrival_timeout_s >= 0.0) o.arena.arrival_timeout_s = c.arrival_timeout_s;
  }

  firefleet::dds::StopSignal stop;  // before any DDS thread exists
  FireServer server(o);
  const auto episodes = server.Run(stop.flag());
  {
    std::uint32_t total = 0;
    for (const auto& e : episodes) total += e.rejected;
    firefleet::events::EventLog(o.events, "fire_server")
        .Emit("rejects", {{"total", total}, {"by_reason", server.RejectSummary()}});
  }

  nlohmann::json list = nlohmann::json::array();
  for (const auto& e : episodes) {
    nlohmann::json j = firefleet::cli::ToJson(e.result);
    j["rejected"] = e.rejected;
    j["missed_commands"] = e.missed_commands;
    j["joined"] = e.joined;
    j["discovery_s"] = e.discovery_s;
    j["wall_s"] = e.wall_s;
    j["resumed_tau"] = e.resumed_tau;
    // The server's own fallbacks (launch adds the agents' from their events).
    j["deviations"] = e.deviations;
    // Steps this server played (a resumed episode's earlier steps were another server's).
    const double played =
        static_cast<double>(e.result.tau_final - std::max<std::int64_t>(0, e.resumed_tau));
    j["tau_per_s"] = e.wall_s > 0 ? played / e.wall_s : 0.0;
    if (e.tracked) {
      const auto& t = *e.tracked;
      j["sim_time_s"] = t.sim_time_s;
      j["distance_m"] = t.distance_m;
      j["min_separation_m"] =
          std::isfinite(t.validity.min_separation_m) ? nlohmann::json(t.validity.min_separation_m)
                                                     : nlohmann::json(nullptr);
      j["collisions"] = t.validity.collisions;
      j["boundary_violations"] = t.validity.boundary_violations;
      j["actuator_violations"] = t.validity.actuator_violations;
      j["body_outside_violations"] = t.validity.body_outside_violations;
      j["arrival_timeouts"] = t.arrival_timeouts;
      j["checked_control_steps"] = t.validity.steps;
      j["unchecked_control_steps"] = t.unchecked_steps;
      j["step_time_s"] = t.step_time_s;
    }
    list.push_back(j);
    std::printf("episode %u: f %.4f  t_final %d  tau_final %lld  digest %s  rejected %u  missed %u\n",
                static_cast<unsigned>(list.size() - 1), e.result.f, e.result.t_final,
                static_cast<long long>(e.result.tau_final), e.result.forest_digest.c_str(),
                e.rejected, e.missed_commands);
  }
  std::fflush(stdout);
  nlohmann::json out = {{"episodes", list},
                        {"rejects", server.RejectSummary()},
                        {"config", firefleet::cli::WorldToJson(world)},
                        {"stopped", stop.stop()}};
  firefleet::cli::WriteJson(out, world.json);
  if (stop.stop()) {
    cli::Log(cli::LogLevel::kInfo, "fire_server: stopped by signal after %zu episode(s)\n", episodes.size());
    return 130;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return firefleet::dds::RunMain("fire_server", Main, argc, argv);
}
