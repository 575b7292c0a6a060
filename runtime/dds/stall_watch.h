// How long the calling loop itself was not running: a process stopped (SIGSTOP, a debugger) or
// starved of the CPU hears nothing while it does not run, so on waking every peer looks silent
// for that long. A loop that wakes at least every `period` calls Gap() each time round; what
// Gap() returns beyond `period` is time it could not have heard anybody, and the silence
// timeouts that decide an outcome (an agent given up, a station gone) do not count it.
// DDS-free.
#pragma once

#include <chrono>

namespace firefleet::dds {

class StallWatch {
 public:
  using Clock = std::chrono::steady_clock;

  // `period`: the loop's longest regular sleep plus some slack.
  explicit StallWatch(std::chrono::milliseconds period) : period_(period) {}

  // The time since the previous call beyond `period` (zero for a loop that kept its rhythm, and
  // for the first call).
  Clock::duration Gap(Clock::time_point now) {
    const Clock::duration d = started_ ? now - last_ : Clock::duration::zero();
    started_ = true;
    last_ = now;
    return d > period_ ? d - period_ : Clock::duration::zero();
  }
  // Starts over (a loop that slept on purpose, e.g. between steps).
  void Reset(Clock::time_point now) {
    started_ = true;
    last_ = now;
  }

 private:
  std::chrono::milliseconds period_;
  bool started_ = false;
  Clock::time_point last_{};
};

}  // namespace firefleet::dds
