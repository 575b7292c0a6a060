#include "runtime/cli/node_command_lines.h"

#include <tuple>

#include "runtime/dds/dds_options.h"

namespace firefleet::cli {

namespace {

// Appends `more` to `a`.
void Append(std::vector<std::string>& a, const std::vector<std::string>& more) {
  a.insert(a.end(), more.begin(), more.end());
}

// Appends "--name value" when `value` is not empty.
void AppendIfSet(std::vector<std::string>& a, const char* name, const std::string& value) {
  if (!value.empty()) a.insert(a.end(), {name, value});
}

// --log-level, the same for every node (runtime/cli/log.h).
void AddLogLevelOption(po::options_description& desc, std::string& level) {
  desc.add_options()("log-level", po::value(&level)->default_value(level),
                     "drop log lines below this level: debug, info, warn or error");
}

// "--log-level LEVEL" unless it is the default, info.
void AppendLogLevel(std::vector<std::string>& a, const std::string& level) {
  if (level != "info") a.insert(a.end(), {"--log-level", level});
}

}  // namespace

// ---- fire_server ------------------------------------------------------------------------------

bool FireServerCommandLine::operator==(const FireServerCommandLine& o) const {
  const auto fields = [](const FireServerCommandLine& x) {
    return std::tie(x.world, x.episodes, x.radio, x.radio_wait_ms, x.tau_period_ms,
                    x.command_timeout_ms, x.agent_timeout_ms, x.join_timeout_ms, x.checkpoint,
                    x.progress, x.poses, x.arena, x.arrival_timeout_s, x.events,
                    x.log_level, x.wait_viewers);
  };
  return fields(*this) == fields(o) && dds::SameDdsOptions(dds, o.dds);
}

void AddOptions(po::options_description& desc, FireServerCommandLine& o) {
  const FireServerCommandLine d;
  AddWorldOptions(desc, o.world);
  dds::AddDdsOptions(desc, o.dds);
  // clang-format off
  desc.add_options()
      ("episodes", po::value(&o.episodes)->default_value(d.episodes),
       "episodes; episode i uses seed + i")
      ("radio", po::value(&o.radio)->default_value(d.radio),
       "relay: simulate the radio channel (take every beacon of a step, broadcast one frame); "
       "fused: simulate it from the known positions and send each agent its image and frame "
       "in one sample; direct: agents hear each other (the agents' --radio must match)")
      ("radio-wait", po::value(&o.radio_wait_ms)->default_value(d.radio_wait_ms),
       "relay: longest wait (ms) for a step's beacons before broadcasting the frame; keep it "
       "a little below the agents' --beacon-wait (a beacon may be late because its agent's "
       "image needed a repair)")
      ("tau-period", po::value(&o.tau_period_ms)->default_value(d.tau_period_ms),
       "paced mode: one agent step every MS milliseconds of wall clock, from the first step's "
       "commands on (0 = lock-step)")
      ("command-timeout", po::value(&o.command_timeout_ms)->default_value(d.command_timeout_ms),
       "lock-step: longest wait (ms) for the commands of one step; a missing one means hover")
      ("agent-timeout", po::value(&o.agent_timeout_ms)->default_value(d.agent_timeout_ms),
       "an agent silent this long (ms) is no longer waited for")
      ("join-timeout", po::value(&o.join_timeout_ms)->default_value(d.join_timeout_ms),
       "longest wait (ms) for all agents to be ready before an episode")
      ("checkpoint", po::value(&o.checkpoint),
       "world checkpoint FILE: written at every model update, resumed from when it exists")
      ("progress", po::bool_switch(&o.progress), "progress lines on stderr")
      ("poses", po::value(&o.poses)->default_value(d.poses),
       "lattice: the world moves the agents (SPEC); tracked: each agent's cell comes from its "
       "robot's pose (the agents run --vehicle unicycle), needs --arena")
      ("arena", po::value(&o.arena), "arena file (INI, deploy/arenas/robotarium.ini)")
      ("arrival-timeout", po::value(&o.arrival_timeout_s)->default_value(d.arrival_timeout_s),
       "tracked: longest simulated time (s) a step waits for the robots to arrive (-1 = the "
       "arena file's)")
      ("events", po::value(&o.events),
       "append structured event records (JSON Lines: given up, taken back, refilled, ...) to "
       "FILE")
      ("wait-for-viewers", po::value(&o.wait_viewers)->default_value(d.wait_viewers),
       "before an episode's first step, also wait (within --join-timeout) until N viewers "
       "(recorders, monitors: readers of the forest and of every camera) have matched, so "
       "that they see the whole episode");
  // clang-format on
  AddLogLevelOption(desc, o.log_level);
}

std::vector<std::string> ToArgs(const FireServerCommandLine& x) {
  std::vector<std::string> a = ToArgs(x.world);
  Append(a, dds::DdsArgs(x.dds));
  Append(a, {"--episodes", std::to_string(x.episodes), "--radio", x.radio, "--radio-wait",
             std::to_string(x.radio_wait_ms), "--tau-period", std::to_string(x.tau_period_ms),
             "--command-timeout", std::to_string(x.command_timeout_ms), "--agent-timeout",
             std::to_string(x.agent_timeout_ms), "--join-timeout",
             std::to_string(x.join_timeout_ms), "--poses", x.poses, "--arrival-timeout",
             ExactText(x.arrival_timeout_s)});
  AppendIfSet(a, "--checkpoint", x.checkpoint);
  AppendIfSet(a, "--arena", x.arena);
  AppendIfSet(a, "--events", x.events);
  if (x.wait_viewers != 0) Append(a, {"--wait-for-viewers", std::to_string(x.wait_viewers)});
  AppendLogLevel(a, x.log_level);
  if (x.progress) a.push_back("--progress");
  return a;
}

// ---- uav_agent --------------------------------------------------------------------------------

bool UavAgentCommandLine::operator==(const UavAgentCommandLine& o) const {
  const auto fields = [](const UavAgentCommandLine& x) {
    return std::tie(x.id, x.world, x.radio, x.beacon_wait_ms, x.peer_timeout_ms, x.refill_wait_ms,
                    x.station_timeout_ms, x.paced, x.resend_ms, x.join_timeout_ms,
                    x.idle_timeout_ms, x.verbose, x.vehicle, x.arena, x.time_scale, x.pose_wait_ms, x.pose_noise, x.heading_noise,
                    x.actuation_noise, x.noise_seed, x.events, x.log_level);
  };
  return fields(*this) == fields(o) && dds::SameDdsOptions(dds, o.dds);
}

void AddOptions(po::options_description& desc, UavAgentCommandLine& o) {
  const UavAgentCommandLine d;
  // clang-format off
  desc.add_options()("id", po::value(&o.id)->required(), "this agent's id K (0 <= K < agents)");
  AddWorldOptions(desc, o.world, kAgent);
  // clang-format off
  desc.add_options()
      ("radio", po::value(&o.radio)->default_value(d.radio),
       "relay: peers' beacons arrive in fire_server's radio frame (fire_server --radio relay); "
       "fused: the frame comes with the camera image in one sample and no beacon is sent "
       "(fire_server --radio fused); direct: from every peer")
      ("beacon-wait", po::value(&o.beacon_wait_ms)->default_value(d.beacon_wait_ms),
       "longest wait (ms) for the other agents' beacons of a step")
      ("peer-timeout", po::value(&o.peer_timeout_ms)->default_value(d.peer_timeout_ms),
       "drop a peer from the nearest-agent choice after this long (ms) without its beacon")
      ("refill-wait", po::value(&o.refill_wait_ms)->default_value(d.refill_wait_ms),
       "paced: longest wait (ms) for a refill grant before hovering for the step")
      ("station-timeout", po::value(&o.station_timeout_ms)->default_value(d.station_timeout_ms),
       "lock-step: wait for a refill grant while the station is heard; hover (a counted "
       "deviation) only once it has been silent this long (ms)")
      ("paced", po::bool_switch(&o.paced),
       "the world is paced (fire_server --tau-period): real-time waits, as a robot's")
      ("resend", po::value(&o.resend_ms)->default_value(d.resend_ms),
       "re-broadcast the current beacon this often (ms) while waiting (recovers lost beacons)")
      ("join-timeout", po::value(&o.join_timeout_ms)->default_value(d.join_timeout_ms),
       "longest wait (ms) for discovery before announcing ready")
      ("idle-timeout", po::value(&o.idle_timeout_ms)->default_value(d.idle_timeout_ms),
       "exit when no camera image arrives for this long (ms; 0 = never)")
      ("verbose", po::bool_switch(&o.verbose), "log episodes and discovery on stderr (the same as --log-level debug)")
      ("vehicle", po::value(&o.vehicle)->default_value(d.vehicle),
       "lattice: the instant lattice move (no poses); unicycle: a simulated robot in --arena "
       "that drives to its cell, avoids the others and publishes its pose")
      ("arena", po::value(&o.arena), "arena file (INI, deploy/arenas/robotarium.ini); needed "
       "by --vehicle unicycle")
      ("time-scale", po::value(&o.time_scale)->default_value(d.time_scale),
       "run the simulated robot K times faster than real time (1 = real time, 0 = unpaced)")
      ("pose-wait", po::value(&o.pose_wait_ms)->default_value(d.pose_wait_ms),
       "longest wait (ms) for the other robots' poses of a control step")
      ("pose-noise", po::value(&o.pose_noise)->default_value(d.pose_noise),
       "simulated tracker noise: standard deviation (m) added to the reported x and y")
      ("heading-noise", po::value(&o.heading_noise)->default_value(d.heading_noise),
       "simulated tracker noise: standard deviation (rad) added to the reported heading")
      ("actuation-noise", po::value(&o.actuation_noise)->default_value(d.actuation_noise),
       "simulated actuation noise: standard deviation (m/s) of each wheel's speed error, as v and "
       "omega see it (core::robots::SetActuationNoise)")
      ("noise-seed", po::value(&o.noise_seed)->default_value(d.noise_seed),
       "seed of the simulated noise (robot K uses seed + K)")
      ("events", po::value(&o.events),
       "append structured event records (JSON Lines: given up, taken back, refilled, ...) to "
       "FILE");
  // clang-format on
  AddLogLevelOption(desc, o.log_level);
  dds::AddDdsOptions(desc, o.dds);
}

UavAgentCommandLine AgentCommandLine(const CommonOptions& world, int id) {
  UavAgentCommandLine a;
  a.id = id;
  a.world = world;
  return a;
}

BaseStationCommandLine StationCommandLine(const CommonOptions& world) {
  BaseStationCommandLine s;
  s.world = world;
  return s;
}

std::vector<std::string> ToArgs(const UavAgentCommandLine& x) {
  std::vector<std::string> a = {
      "--id",           std::to_string(x.id),
      "--radio",        x.radio,
      "--beacon-wait",  std::to_string(x.beacon_wait_ms),
      "--peer-timeout", std::to_string(x.peer_timeout_ms),
      "--refill-wait",  std::to_string(x.refill_wait_ms),
      "--station-timeout", std::to_string(x.station_timeout_ms),
      "--resend",       std::to_string(x.resend_ms),
      "--join-timeout", std::to_string(x.join_timeout_ms),
      "--idle-timeout", std::to_string(x.idle_timeout_ms),
      "--vehicle",      x.vehicle,
      "--time-scale",   ExactText(x.time_scale),
      "--pose-wait",    std::to_string(x.pose_wait_ms),
      "--pose-noise",   ExactText(x.pose_noise),
      "--heading-noise", ExactText(x.heading_noise),
      "--actuation-noise", ExactText(x.actuation_noise),
      "--noise-seed",   std::to_string(x.noise_seed)};
  Append(a, ToArgs(x.world, kAgent));
  AppendIfSet(a, "--arena", x.arena);
  AppendIfSet(a, "--events", x.events);
  AppendLogLevel(a, x.log_level);
  if (x.verbose) a.push_back("--verbose");
  if (x.paced) a.push_back("--paced");
  Append(a, dds::DdsArgs(x.dds));
  return a;
}

// ---- base_station -----------------------------------------------------------------------------

bool BaseStationCommandLine::operator==(const BaseStationCommandLine& o) const {
  const auto fields = [](const BaseStationCommandLine& x) {
    return std::tie(x.world, x.capacity, x.stock, x.idle_timeout_ms,
                    x.events, x.log_level);
  };
  return fields(*this) == fields(o) && dds::SameDdsOptions(dds, o.dds);
}

void AddOptions(po::options_description& desc, BaseStationCommandLine& o) {
  const BaseStationCommandLine d;
  AddWorldOptions(desc, o.world, kStation);
  // clang-format off
  desc.add_options()
      ("capacity", po::value(&o.capacity)->default_value(d.capacity), "retardant units per refill")
      ("stock", po::value(&o.stock)->default_value(d.stock), "refills it can grant (-1 = unlimited)")
      ("idle-timeout", po::value(&o.idle_timeout_ms)->default_value(d.idle_timeout_ms),
       "exit after this long (ms) without a request (0 = never)")
      ("events", po::value(&o.events),
       "append structured event records (JSON Lines: given up, taken back, refilled, ...) to "
       "FILE");
  // clang-format on
  AddLogLevelOption(desc, o.log_level);
  dds::AddDdsOptions(desc, o.dds);
}

std::vector<std::string> ToArgs(const BaseStationCommandLine& x) {
  std::vector<std::string> a = ToArgs(x.world, kStation);
  Append(a, {"--capacity", std::to_string(x.capacity), "--stock", std::to_string(x.stock),
             "--idle-timeout", std::to_string(x.idle_timeout_ms)});
  AppendIfSet(a, "--events", x.events);
  AppendLogLevel(a, x.log_level);
  Append(a, dds::DdsArgs(x.dds));
  return a;
}

}  // namespace firefleet::cli
