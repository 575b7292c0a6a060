#include "fire_server/node.h"

#include <algorithm>
#include <cstdio>

#include "runtime/cli/log.h"
#include "runtime/core/check.h"
#include "runtime/core/robots/arena.h"
#include "runtime/dds/dds_options.h"
#include "runtime/dds/stop_signal.h"
#include "runtime/events/event_log.h"

namespace firefleet::fire_server {

FireServerOptions OptionsOf(cli::FireServerCommandLine& c) {
  cli::FinishWorldOptions(c.world);
  FireServerOptions o;
  o.world = c.world.world;
  o.world_match = cli::MatchText(c.world);
  o.seed = static_cast<std::uint64_t>(c.world.seed);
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
  o.radio = dds::ParseRadio(c.radio);
  FIREFLEET_THROW_UNLESS(c.poses == "lattice" || c.poses == "tracked", "unknown --poses '",
                         c.poses, "' (expected lattice or tracked)");
  o.tracked = c.poses == "tracked";
  FIREFLEET_THROW_UNLESS(!o.tracked || !c.arena.empty(), "--poses tracked needs --arena FILE");
  if (!c.arena.empty()) {
    o.arena = core::robots::LoadArenaFile(c.arena);
    if (c.arrival_timeout_s >= 0.0) o.arena.arrival_timeout_s = c.arrival_timeout_s;
  }
  return o;
}

nlohmann::json EpisodeJson(const ServerEpisode& e) {
  nlohmann::json j = cli::ToJson(e.result);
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
    cli::AddValidityJson(t.validity, j);
    j["arrival_timeouts"] = t.arrival_timeouts;
    j["checked_control_steps"] = t.validity.steps;
    j["unchecked_control_steps"] = t.unchecked_steps;
    j["step_time_s"] = t.step_time_s;
  }
  return j;
}

int RunNode(cli::FireServerCommandLine& c) {
  cli::SetLogLevel(cli::ParseLogLevel(c.log_level));
  const FireServerOptions o = OptionsOf(c);
  dds::StopSignal stop;  // before any DDS thread exists
  FireServer server(o);
  const std::vector<ServerEpisode> episodes = server.Run(stop.flag());
  std::uint32_t rejected = 0;
  for (const ServerEpisode& e : episodes) rejected += e.rejected;
  events::EventLog(o.events, "fire_server")
      .Emit("rejects", {{"total", rejected}, {"by_reason", server.RejectSummary()}});

  nlohmann::json list = nlohmann::json::array();
  for (const ServerEpisode& e : episodes) {
    std::printf("episode %zu: f %.4f  t_final %d  tau_final %lld  digest %s  rejected %u  "
                "missed %u\n",
                list.size(), e.result.f, e.result.t_final,
                static_cast<long long>(e.result.tau_final), e.result.forest_digest.c_str(),
                e.rejected, e.missed_commands);
    list.push_back(EpisodeJson(e));
  }
  std::fflush(stdout);
  cli::WriteJson({{"episodes", list},
                  {"rejects", server.RejectSummary()},
                  {"config", cli::WorldToJson(c.world)},
                  {"stopped", stop.stop()}},
                 c.world.json);
  if (!stop.stop()) return 0;
  cli::Log(cli::LogLevel::kInfo, "fire_server: stopped by signal after %zu episode(s)\n",
           episodes.size());
  return 130;
}

}  // namespace firefleet::fire_server
