#include "runtime/dds/stop_signal.h"

#include <signal.h>

#include <ctime>

namespace firefleet::dds {

namespace {
sigset_t StopSet() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  return set;
}
}  // namespace

StopSignal::StopSignal() {
  const sigset_t set = StopSet();
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  watcher_ = std::thread([this] {
    const sigset_t wait_set = StopSet();
    const timespec slice{0, 100'000'000};  // re-check quit_ every 100 ms
    while (!quit_.load()) {
      const int sig = sigtimedwait(&wait_set, nullptr, &slice);
      if (sig == SIGINT || sig == SIGTERM) {
        signal_ = sig;
        stop_ = true;
      }
    }
  });
}

StopSignal::~StopSignal() {
  quit_ = true;
  watcher_.join();
}

}  // namespace firefleet::dds
