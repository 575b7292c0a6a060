// The name of an episode's outcome class (core::Classify, SPEC §1) as the JSON results and the
// text summaries write it: "loss", "limited" or "win".
#pragma once

#include "runtime/core/simulator.h"

namespace firefleet::cli {

inline const char* OutcomeName(core::Outcome outcome) {
  switch (outcome) {
    case core::Outcome::kLoss: return "loss";
    case core::Outcome::kLimited: return "limited";
    case core::Outcome::kWin: return "win";
  }
  return "loss";
}

// The outcome name of healthy fraction `f`.
inline const char* OutcomeName(double f) { return OutcomeName(core::Classify(f)); }

}  // namespace firefleet::cli
