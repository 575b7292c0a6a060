// An agent's onboard state and the step's decision (SPEC §2): memory c, the retardant tank and
// its refill, the interval memory of treated cells, and the move kept inside the world's bounds.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "runtime/core/bounds.h"
#include "runtime/core/cell_set.h"
#include "runtime/core/geometry.h"
#include "runtime/core/nearest_agents.h"
#include "runtime/core/observation.h"

namespace firefleet::core {

// Refill behaviour when a limited tank runs empty (SPEC §2).
enum class RefillMode { kStation, kNever, kLegacy };
const char* RefillModeName(RefillMode mode);
// Parses "station", "never" or "legacy"; throws firefleet::Error otherwise.
RefillMode ParseRefillMode(const std::string& name);

// What an agent sends to the world for one step.
struct Decision {
  Move move = Move::kStay;
  bool drop = false;        // dump retardant on the target cell (it is burning)
  bool to_station = false;  // after moving (and dropping), fly to the base station
};

// The model-update interval an agent assumes when it is not told (SPEC §2's default u_limit).
inline constexpr int kDefaultULimit = 6;

// An agent's onboard state: memory c, its retardant tank and the cells it knows to be treated in
// the current model-update interval. The same class runs in the in-process simulator and in the
// uav_agent process.
class AgentBrain {
 public:
  // capacity 0 = unlimited; u_limit = agent steps per model update (the world's, SPEC §2);
  // frame = where the agent may go (AllowedFrame of the world's --bounds; default unbounded).
  AgentBrain(int id, int capacity, RefillMode mode, int u_limit = kDefaultULimit, Frame frame = {});

  int id() const { return id_; }
  bool memory() const { return memory_; }
  int tank() const { return tank_; }
  bool unlimited() const { return capacity_ == 0 || tank_ < 0; }
  bool parked() const { return parked_; }
  // True when the agent waits at the station for a refill (station mode, tank empty).
  bool needs_refill() const { return needs_refill_; }

  const Frame& frame() const { return frame_; }

  // Updates memory c from the image of `obs` (the image taken before moving) and returns obs
  // with its `memory`, tank and `allowed` fields set.
  Observation Sense(Observation obs);
  // Sense() plus the interval memory: when obs.tau >= 0, forgets the remembered cells at the
  // start of a model-update interval (tau % u_limit == 0), else remembers obs.p and every heard
  // beacon position within u_limit + 1 cells (Chebyshev) of obs.p (the positions after the
  // previous step, which belongs to the same interval). Then sets obs.treated from the memory.
  // `heard` may contain this agent's own id (skipped; obs.p is used) and beacons out of reach
  // (ignored), in any order. O(1) per heard beacon; allocates only while the memory grows past
  // its largest size so far.
  Observation Sense(Observation obs, std::span<const Beacon> heard);
  // The same two, on `obs` in place (what the in-process simulation calls: no copies).
  void SenseInPlace(Observation& obs);
  void SenseInPlace(Observation& obs, std::span<const Beacon> heard);
  // Cells remembered as treated in the current interval (agent frame), for tests.
  std::span<const Vec2i> treated_cells() const { return treated_.cells(); }

  // Turns the policy's move into the step's decision: first the move is kept in the frame
  // (BoundedMove; the decision's move is the one executed), then retardant, tank accounting and
  // refill. `obs` is the one returned by Sense() this step.
  Decision Commit(const Observation& obs, Move move);

  // Station mode: the base station granted a refill; the tank is full again.
  void Refill();

 private:
  int id_;
  int capacity_;
  RefillMode mode_;
  int u_limit_;
  Frame frame_;
  CellSet treated_;  // cells stood on since the interval began
  int tank_;
  bool memory_ = false;
  bool parked_ = false;        // never mode: empty for good
  bool legacy_empty_ = false;  // legacy mode: tank hit 0, waiting at the station
  bool needs_refill_ = false;
};

}  // namespace firefleet::core
