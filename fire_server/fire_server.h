// fire_server: the world process. Owns the forest, the world generator, the clock and the true
// agent poses (a core::World); publishes ticks, per-agent camera images, forest frames, the fire
// alert and episode results; applies the agents' commands, lock-step (default) or paced.
// Debugging aid: with FIREFLEET_TRACE set in the environment it prints every agent's pose and
// applied move per step on stderr ("trace tau k x y dx dy drop").
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fire_server/tracker.h"
#include "runtime/core/robots/arena.h"
#include "runtime/core/simulator.h"
#include "runtime/core/world.h"
#include "runtime/dds/convert.h"
#include "runtime/dds/participant.h"

namespace firefleet::fire_server {

struct FireServerOptions {
  core::WorldConfig world;
  // What the agents must share of `world` (cli::MatchText), sent with every fire alert.
  std::string world_match;
  std::uint64_t seed = 0;       // episode i uses seed + i
  int episodes = 1;
  dds::ParticipantOptions dds;
  // kRelay: the server also simulates the radio channel: it takes every agent's beacon of the
  // step and broadcasts one RadioFrame with all of them (the agents must run --radio relay).
  // kFused: it simulates the channel from the agents' true positions and sends each agent one
  // StepInput (image and frame) per step (the agents must run --radio fused).
  dds::Radio radio = dds::Radio::kFused;
  int radio_wait_ms = 400;      // relay: longest wait for a step's beacons before broadcasting
  int tau_period_ms = 0;        // 0 = lock-step; > 0 = paced: one step every tau_period_ms
  // Lock-step waits for the commands of every agent still waited for, however long they take;
  // past this wait it logs whom it waits for. (Paced: the step's period is the deadline.)
  int command_timeout_ms = 2000;
  // An agent that has not answered a step for this long (its command, its beacon or its status
  // of the step) is no longer waited for: a counted deviation. Time the server itself was not
  // running (stopped, starved) does not count.
  int agent_timeout_ms = 3000;
  int join_timeout_ms = 60000;  // longest wait for every agent to announce itself ready
  // Viewers to wait for (within the join timeout) before an episode's first step: readers of
  // the forest and, beyond the agents' own, of every camera (recorders, monitors), so that a
  // tool started beside the fleet records the whole episode. 0 = do not wait.
  int wait_viewers = 0;
  bool progress = false;        // progress lines on stderr
  // World checkpoint file (runtime/core/checkpoint.h): written atomically at the start of every
  // episode and at every model update; when it exists at start, the server resumes that episode
  // from it, so a killed and restarted server loses no completed model update. Removed after
  // the last episode. "" = no checkpoints.
  std::string checkpoint;
  // Tracked mode (--poses tracked, needs an arena): the world takes each agent's cell from its
  // robot's pose (firefleet/robot/pose) instead of moving it; a step ends when every live robot
  // has arrived in its commanded cell, or after the arena's arrival timeout (simulated seconds),
  // and a late robot counts as where its pose says.
  bool tracked = false;
  core::robots::Arena arena;
  // Structured event records (JSON Lines: given_up, taken_back, rejoined, resumed); "" = none.
  std::string events;
};

// What one episode gave, as fire_server saw it.
struct ServerEpisode {
  core::EpisodeResult result;
  std::uint32_t rejected = 0;          // received samples rejected during the episode
  std::uint32_t missed_commands = 0;   // agent-steps without a valid command (hover)
  int joined = 0;                      // agents ready when the episode started
  double discovery_s = 0.0;            // time from server start (or episode end) to all ready
  double wall_s = 0.0;                 // stepping time
  std::int64_t resumed_tau = -1;       // the step the episode resumed at from a checkpoint
  std::optional<TrackedEpisodeStats> tracked;  // tracked mode only
  // The fallbacks this server took that can change the episode, by kind (events::kAgentGivenUp,
  // kCommandTimeout, kLatePose); empty = the server's part of the episode was exact.
  std::map<std::string, int> deviations;
};

class FireServer {
 public:
  // Creates the DDS participant and endpoints; throws firefleet::Error on bad options.
  explicit FireServer(const FireServerOptions& options);
  ~FireServer();
  FireServer(const FireServer&) = delete;
  FireServer& operator=(const FireServer&) = delete;

  // Runs every episode. Returns the finished episodes (fewer when `stop` became true).
  std::vector<ServerEpisode> Run(const std::atomic<bool>& stop);

  // Samples rejected so far, by reason ("bad_move=3 ...").
  std::string RejectSummary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace firefleet::fire_server
