// A wake-up counter shared by the readers of one node: DDS listener threads call Notify() when
// data or a match arrives; the node's own thread waits on it with a deadline. No DDS include.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>

namespace firefleet::dds {

using Clock = std::chrono::steady_clock;

class Waker {
 public:
  // Bumps the generation and wakes every waiting thread. Safe from any thread.
  void Notify() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++generation_;
    }
    cv_.notify_all();
  }

  // The current generation; pass it to WaitUntil() after draining the readers.
  std::uint64_t generation() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return generation_;
  }

  // Blocks until the generation differs from `seen` or `deadline` passes. Returns false on
  // timeout.
  bool WaitUntil(std::uint64_t seen, Clock::time_point deadline) {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_until(lock, deadline, [&] { return generation_ != seen; });
  }

 private:
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::uint64_t generation_ = 0;
};

}  // namespace firefleet::dds
