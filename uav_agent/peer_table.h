// uav_agent: what this agent has heard from the others over the radio (their beacons, direct or
// relayed by fire_server), and which of them it still counts as alive. DDS-free: the caller
// validates each beacon and hands in its content.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <utility>
#include <vector>

#include "runtime/core/nearest_agents.h"
#include "uav_agent/rewind_buffer.h"

namespace firefleet::uav_agent {

class PeerTable {
 public:
  using Clock = std::chrono::steady_clock;

  // `agents` ids 0..agents-1, of which `self_id` is this agent; a peer unheard for `timeout` is
  // no longer alive.
  PeerTable(int agents, int self_id, std::chrono::milliseconds timeout);

  // This agent entered `episode` at `now`: beacons of other episodes are forgotten, and every
  // peer gets `timeout` from now to be heard.
  void StartEpisode(std::uint32_t episode, Clock::time_point now);
  // A valid beacon of peer `id` (not this agent) for (episode, tau) at position p.
  void Hear(int id, std::uint32_t episode, std::int64_t tau, core::Vec2i p, Clock::time_point now);
  // Peer `id` showed it is alive another way (its robot's pose) in `episode`.
  void Touch(int id, std::uint32_t episode, Clock::time_point now);

  // Live peers whose beacon of step `tau` of the current episode has not arrived.
  int Missing(std::int64_t tau, Clock::time_point now) const;

  // The beacons this agent acts on at step `tau`: every live peer's beacon of that step, else its
  // newest older one (then counted in `stale`). Peers that were used at the previous step and
  // are not now are listed in `dropped`.
  struct Heard {
    std::vector<core::Beacon> beacons;
    int stale = 0;
    std::vector<int> dropped;
  };
  void Collect(std::int64_t tau, Clock::time_point now, Heard* out);

  // Peer `id`'s newest beacon position in `episode`, or false when none was heard.
  bool Position(int id, std::uint32_t episode, core::Vec2i* p) const;
  int agents() const { return static_cast<int>(peers_.size()); }

 private:
  struct Peer {
    bool heard = false;  // a beacon of `episode` arrived
    std::uint32_t episode = 0;
    std::int64_t tau = -1;
    core::Vec2i p;
    Clock::time_point last_heard{};
    bool used = false;  // used at the previous step
    // Beacons by step (slot tau % kMaxRewind): after a server restart the world replays steps,
    // and a peer's beacon of step tau is the one to use again.
    std::array<std::pair<std::int64_t, core::Vec2i>, kMaxRewind> history;
    Peer() { history.fill({-1, core::Vec2i{}}); }
    // The beacon of step `tau`, else the newest older one (stale), else null.
    const std::pair<std::int64_t, core::Vec2i>* At(std::int64_t tau) const;
  };
  bool Alive(const Peer& peer, Clock::time_point now) const;

  int self_id_;
  std::chrono::milliseconds timeout_;
  std::uint32_t episode_ = 0;
  Clock::time_point episode_start_{};
  std::vector<Peer> peers_;
};

}  // namespace firefleet::uav_agent
