// fire_server --radio relay: the server plays the radio channel. It takes every live agent's
// beacon of a step and broadcasts them in one frame. DDS-free: the caller feeds in the beacons
// (already checked and owner-checked) and sends the frames this says are due.
//
// Per step, a state machine:
//   kCollecting --(every live agent's beacon in, or radio_wait after the step began)--> kSent
//   kSent --(a late beacon, or a repeat from an agent still waiting for the frame)--> kStale
//   kStale --(10 ms after the last broadcast)--> kSent   (the frame goes out again, with
//                                                          every beacon heard so far)
#pragma once

#include <chrono>
#include <cstdint>
#include <vector>

#include "runtime/core/nearest_agents.h"

namespace firefleet::fire_server {

class BeaconRelay {
 public:
  using Clock = std::chrono::steady_clock;
  enum class State { kCollecting, kSent, kStale };
  static constexpr std::chrono::milliseconds kRepeatGap{10};

  BeaconRelay(int agents, std::chrono::milliseconds radio_wait);

  // A new step began at `start`: no beacon yet.
  void StartStep(Clock::time_point start);
  // Agent `id`'s beacon of the current step at p. `answered`: the agent already sent its
  // command for the step. Returns true when it is the agent's first beacon of the step.
  bool OnBeacon(int id, core::Vec2i p, bool answered);

  // Whether a frame should go out now, given how many live agents' beacons are missing.
  bool Due(Clock::time_point now, int missing_live) const;
  // The frame's content: every beacon of the step heard so far, in id order.
  const std::vector<core::Beacon>& Frame();
  // The frame went out at `now`.
  void Sent(Clock::time_point now);
  // The latest time to wake up at to send the next due frame (max() when none is pending).
  Clock::time_point NextWake() const;

  State state() const { return state_; }
  bool has_beacon(int id) const { return has_[static_cast<std::size_t>(id)]; }

 private:
  std::chrono::milliseconds radio_wait_;
  State state_ = State::kCollecting;
  Clock::time_point step_start_{};
  Clock::time_point sent_at_{};
  std::vector<bool> has_;
  std::vector<core::Vec2i> p_;
  std::vector<core::Beacon> frame_;
};

}  // namespace firefleet::fire_server
