// Floating-point environment for the network: flush-to-zero (FTZ) and denormals-are-zero (DAZ).
//
// Denormal floats appear in long Adam runs (tiny second moments, decaying weights) and can slow
// SSE/AVX arithmetic by 10-100x. Both training and inference run under FTZ/DAZ; the flags live in
// the per-thread MXCSR register, so the guard is set on the thread that does the arithmetic.
#pragma once

#if defined(__SSE__) || defined(__x86_64__)
#include <xmmintrin.h>
#endif

namespace firefleet::learning {

// Sets FTZ and DAZ on the calling thread for the guard's lifetime and restores the previous
// state on destruction. A no-op on CPUs without MXCSR.
class ScopedFlushDenormals {
 public:
  ScopedFlushDenormals() {
#if defined(__SSE__) || defined(__x86_64__)
    saved_ = _mm_getcsr();
    _mm_setcsr(saved_ | kFtz | kDaz);
#endif
  }
  ~ScopedFlushDenormals() {
#if defined(__SSE__) || defined(__x86_64__)
    _mm_setcsr(saved_);
#endif
  }
  ScopedFlushDenormals(const ScopedFlushDenormals&) = delete;
  ScopedFlushDenormals& operator=(const ScopedFlushDenormals&) = delete;

  // True when both FTZ and DAZ are set on the calling thread.
  static bool Active() {
#if defined(__SSE__) || defined(__x86_64__)
    return (_mm_getcsr() & (kFtz | kDaz)) == (kFtz | kDaz);
#else
    return false;
#endif
  }

 private:
  static constexpr unsigned kFtz = 0x8000;  // MXCSR bit 15
  static constexpr unsigned kDaz = 0x0040;  // MXCSR bit 6
  unsigned saved_ = 0;
};

}  // namespace firefleet::learning
