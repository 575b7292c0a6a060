#include "runtime/core/brain.h"

#include <algorithm>
#include <cstdlib>

#include "runtime/core/check.h"
#include "runtime/core/enum_names.h"

namespace firefleet::core {

namespace {
constexpr EnumName<RefillMode> kRefillModes[] = {
    {RefillMode::kStation, "station"}, {RefillMode::kNever, "never"}, {RefillMode::kLegacy, "legacy"}};
}  // namespace

const char* RefillModeName(RefillMode mode) { return NameOf<RefillMode>(kRefillModes, mode); }

RefillMode ParseRefillMode(const std::string& name) {
  return ParseName<RefillMode>(kRefillModes, name, "refill mode");
}

AgentBrain::AgentBrain(int id, int capacity, RefillMode mode, int u_limit, Frame frame)
    : id_(id), capacity_(capacity), mode_(mode), u_limit_(u_limit), frame_(frame), tank_(capacity) {
  FIREFLEET_THROW_UNLESS(capacity >= 0, "capacity must be >= 0 (0 = unlimited), got ", capacity);
  FIREFLEET_THROW_UNLESS(u_limit >= 1, "u_limit must be >= 1, got ", u_limit);
}

Observation AgentBrain::Sense(Observation obs, std::span<const Beacon> heard) {
  SenseInPlace(obs, heard);
  return obs;
}

Observation AgentBrain::Sense(Observation obs) {
  SenseInPlace(obs);
  return obs;
}

void AgentBrain::SenseInPlace(Observation& obs, std::span<const Beacon> heard) {
  SenseInPlace(obs);
  if (obs.tau < 0) return;
  if (obs.tau % u_limit_ == 0) {
    // A model update came after the previous step (or the episode starts): no tree is treated.
    treated_.Clear();
  } else {
    // The positions after the previous step, which was in this interval: whoever stands on a
    // burning tree dumped on it then. Only cells this agent can still reach in the interval.
    const auto remember = [&](Vec2i c) {
      if (std::max(std::abs(c.x - obs.p.x), std::abs(c.y - obs.p.y)) > u_limit_ + 1) return;
      treated_.Insert(c);
    };
    remember(obs.p);
    for (const Beacon& b : heard) {
      if (b.id != id_) remember(b.p);
    }
  }
  obs.treated = 0;
  for (int m = 0; m < kNumMoves; ++m) {
    if (treated_.Contains(obs.p + Delta(static_cast<Move>(m)))) {
      obs.treated |= static_cast<std::uint16_t>(1u << m);
    }
  }
}

void AgentBrain::SenseInPlace(Observation& obs) {
  if (!parked_ && !needs_refill_ && obs.image.Centre() != Tree::kHealthy) memory_ = true;
  obs.memory = memory_;
  obs.tank = unlimited() ? -1 : tank_;
  obs.capacity = capacity_;
  obs.allowed = AllowedMoves(frame_, obs.p);
}

Decision AgentBrain::Commit(const Observation& obs, Move move) {
  if (parked_ || needs_refill_) return {};  // hover / stay parked
  Decision dec;
  dec.move = BoundedMove(frame_, obs.p, move);
  const Vec2i d = Delta(dec.move);
  if (obs.image.AtOffset(d.x, d.y) == Tree::kOnFire) {
    dec.drop = true;
    if (capacity_ == 0) return dec;
    if (legacy_empty_) {
      // The reference code's behaviour: a dump from an "empty" tank drives it negative, and a
      // negative tank never reads empty again.
      legacy_empty_ = false;
      tank_ = -1;
      return dec;
    }
    --tank_;
    if (tank_ == 0) {
      dec.to_station = true;
      memory_ = false;
      switch (mode_) {
        case RefillMode::kStation: needs_refill_ = true; break;
        case RefillMode::kNever: parked_ = true; break;
        case RefillMode::kLegacy: legacy_empty_ = true; break;
      }
    }
  } else if (legacy_empty_) {
    dec.to_station = true;  // put back at the station
    memory_ = false;
  }
  return dec;
}

void AgentBrain::Refill() {
  tank_ = capacity_;
  needs_refill_ = false;
  memory_ = false;
}

}  // namespace firefleet::core
