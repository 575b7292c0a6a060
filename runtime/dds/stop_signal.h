// SIGINT / SIGTERM handling for the node processes, in the house style: the signals are
// blocked before any DDS thread starts and a watcher thread waits for them with sigtimedwait;
// no handler runs, nothing prints from signal context. The node loop polls stop().
#pragma once

#include <atomic>
#include <thread>

namespace firefleet::dds {

class StopSignal {
 public:
  // Blocks SIGINT and SIGTERM in the calling thread (call before creating any thread, so every
  // later thread inherits the mask) and starts the watcher. Node loops wait in slices of at most
  // 100 ms and check stop() between them.
  StopSignal();
  ~StopSignal();
  StopSignal(const StopSignal&) = delete;
  StopSignal& operator=(const StopSignal&) = delete;

  // True once SIGINT or SIGTERM arrived.
  bool stop() const { return stop_.load(); }
  const std::atomic<bool>& flag() const { return stop_; }
  // The signal that arrived, 0 if none.
  int signal() const { return signal_.load(); }

 private:
  std::atomic<bool> stop_{false};
  std::atomic<bool> quit_{false};
  std::atomic<int> signal_{0};
  std::thread watcher_;
};

}  // namespace firefleet::dds
