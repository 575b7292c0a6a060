#include "fire_server/roster.h"

#include <algorithm>

namespace firefleet::fire_server {

AgentRoster::AgentRoster(int agents, std::chrono::milliseconds silence)
    : silence_(silence), slots_(static_cast<std::size_t>(agents)) {}

AgentRoster::StatusOutcome AgentRoster::OnStatus(int id, const ParticipantId& from, bool ready,
                                                 Clock::time_point now) {
  Slot& s = slots_[Index(id)];
  StatusOutcome out;
  if (s.bound && s.owner != from) {
    // Owned by a participant still waited for, or one that still talks.
    if (s.alive || now - s.last_heard <= silence_) return out;
    out.rejoined = true;  // the old owner is gone: a restarted agent takes the id over
  }
  out.accepted = true;
  const bool first = !s.bound || out.rejoined;
  s.bound = true;
  s.owner = from;
  s.ready = ready;
  s.last_heard = now;
  if (first) s.last_answer = now;
  if (!ready) return out;
  if (out.rejoined && s.given_up) {
    out.taken_back = TakeBack(id, now);
  } else if (!s.ever_ready || out.rejoined) {
    s.alive = true;  // joins the lock-step
    s.last_answer = now;
  }
  s.ever_ready = true;
  return out;
}

bool AgentRoster::TakeBack(int id, Clock::time_point now) {
  Slot& s = slots_[Index(id)];
  s.last_answer = now;
  s.last_heard = now;
  if (s.alive) return false;
  s.alive = true;
  s.given_up = false;
  return true;
}

std::vector<int> AgentRoster::GiveUpSilent(Clock::time_point now,
                                           std::chrono::milliseconds timeout) {
  std::vector<int> out;
  for (int k = 0; k < agents(); ++k) {
    Slot& s = slots_[Index(k)];
    if (!s.alive || s.has_command || now - s.last_answer <= timeout) continue;
    s.alive = false;
    s.given_up = true;
    out.push_back(k);
  }
  return out;
}

void AgentRoster::Pause(Clock::duration gap) {
  for (Slot& s : slots_) {
    s.last_answer += gap;
    s.last_heard += gap;
  }
}

int AgentRoster::ready_count() const {
  return static_cast<int>(
      std::count_if(slots_.begin(), slots_.end(), [](const Slot& s) { return s.ready; }));
}

void AgentRoster::StartStep() {
  for (Slot& s : slots_) s.has_command = false;
}

bool AgentRoster::SetCommand(int id, const core::Decision& d) {
  Slot& s = slots_[Index(id)];
  if (s.has_command) return false;
  s.has_command = true;
  s.command = d;
  return true;
}

int AgentRoster::MissingCommands() const {
  return static_cast<int>(std::count_if(slots_.begin(), slots_.end(), [](const Slot& s) {
    return s.alive && !s.has_command;
  }));
}

}  // namespace firefleet::fire_server
