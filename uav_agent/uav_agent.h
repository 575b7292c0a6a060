// uav_agent: the onboard process of one UAV. Senses only its camera image, the fire alert and
// the other agents' beacons; runs the approach rule and a policy (core::MoveChooser); owns its
// tank (core::AgentBrain); asks the base station for refills.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "runtime/core/bounds.h"
#include "runtime/core/brain.h"
#include "runtime/core/robots/arena.h"
#include "runtime/core/robots/vehicle.h"
#include "runtime/core/world.h"
#include "runtime/dds/convert.h"
#include "runtime/dds/participant.h"

namespace firefleet::uav_agent {

struct UavAgentOptions {
  int id = 0;                  // this agent's id, 0 <= id < agents
  // The world this agent flies in: the world options of its command line (the table's kAgent
  // rows, runtime/cli/world_option_table.h) after FinishWorldOptions. Of it the agent uses the
  // fleet size C (ids 0..C-1), the capacity d, the refill mode, u_limit (where the brain's
  // interval memory of treated trees starts over), the bounds (the brain keeps every move in
  // world.AllowedFrame()), the forest side (cell -> metres), the station cell (where a
  // to_station command drives) and the camera. It must be fire_server's: `world_match`.
  core::WorldConfig world;
  std::string policy = "heuristic";  // heuristic | madqn
  std::string model;           // madqn model file; empty = shipped default
  // The world this agent runs (cli::MatchText of its world options); a fire alert whose world
  // differs stops the agent with one error naming the option ("" = no check).
  std::string world_match;
  dds::ParticipantOptions dds;
  // kFused (default): peers' positions come with the camera image in fire_server's StepInput
  // (fire_server --radio fused) and the agent sends no beacon. kRelay: in fire_server's
  // RadioFrame; kDirect: from every peer's beacon writer. The agent's own beacon goes out the
  // same way (relay: to fire_server).
  dds::Radio radio = dds::Radio::kFused;
  int beacon_wait_ms = 500;    // longest wait for the other live agents' beacons of a step
  int peer_timeout_ms = 2000;  // a peer unheard this long is dropped from the nearest choice
  // Lock-step (the default): a refill grant is waited for as long as the station lives (heard
  // within station_timeout_ms; the agent's own stops do not count), so the outcome does not
  // depend on timing; only a station gone that long makes the agent hover, a counted deviation.
  // Paced: a robot's real-time wait of refill_wait_ms, then it hovers for the step.
  bool lock_step = true;
  int refill_wait_ms = 500;    // paced: longest wait for a refill grant before hovering a step
  int station_timeout_ms = 15000;  // lock-step: the station is gone after this long unheard
  int resend_ms = 50;          // re-broadcast the current beacon this often while waiting
  int join_timeout_ms = 60000; // longest wait for discovery before announcing ready anyway
  int idle_timeout_ms = 0;     // exit when no camera image arrives this long (0 = never)
  // Structured event records (JSON Lines: replayed, refilled, peer_dropped); "" = none.
  std::string events;
  // The vehicle below the brain (docs/robots.md). kLattice: the instant move of SPEC §2, no
  // poses (today's behaviour, bit for bit). kUnicycle: a simulated robot in `arena` that drives
  // to the commanded cell, avoids the others with a barrier certificate on the poses it hears
  // and publishes its pose every control step.
  core::robots::VehicleKind vehicle = core::robots::VehicleKind::kLattice;
  core::robots::Arena arena;            // used by vehicle != kLattice
  double time_scale = 1.0;              // simulated seconds per wall second; 0 = unpaced
  int pose_wait_ms = 20;                // longest wait for the peers' poses of a control step
  core::robots::VehicleNoise noise;     // simulated actuation and pose noise (0 = none)
};

// What the agent did, for logs and tests.
struct UavAgentStats {
  std::int64_t steps = 0;          // commands sent
  std::int64_t stale_beacons = 0;  // steps where a live peer's beacon was late (old position)
  std::int64_t refills = 0;        // grants applied
  std::int64_t hover_steps = 0;    // steps spent waiting for a refill
  std::uint32_t rejected = 0;      // received samples rejected
  double discovery_s = 0.0;        // start to ready
  std::int64_t control_steps = 0;  // vehicle control steps run (unicycle)
  std::int64_t late_control_steps = 0;  // of those, run without every live peer's last pose
  std::int64_t deviations = 0;     // fallbacks that can change the episode (events "deviation")
  bool finished = false;           // saw the last episode's result
};

class UavAgent {
 public:
  // Creates the participant and endpoints; throws firefleet::Error on bad options.
  explicit UavAgent(const UavAgentOptions& options);
  ~UavAgent();
  UavAgent(const UavAgent&) = delete;
  UavAgent& operator=(const UavAgent&) = delete;

  // Announces itself, then acts on every camera image until the last episode's result arrives,
  // the idle timeout passes or `stop` becomes true.
  UavAgentStats Run(const std::atomic<bool>& stop);

  // Rejected samples by reason.
  std::string RejectSummary() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace firefleet::uav_agent
