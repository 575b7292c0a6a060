// fire_server: who speaks for each agent id, and whom the lock-step waits for. DDS-free: the
// caller hands in the sending participant of every sample it has checked for content.
//
// The rule, in one place: an id is bound to the first participant that announces it (its
// status). Only that owner's commands, beacons and poses count for the id. Another participant
// may take the id over only by its status, and only once the owner is no longer waited for and
// has sent nothing at all -- no status, beacon, command or pose -- for `silence` (a restarted
// agent: its old participant is dead). An owner that is merely slow, or deaf, still talks, so a
// forger cannot take its id by waiting for it to fall behind.
//
// Waited for is who takes part in the steps: an agent that has not answered a step (a command,
// or its beacon of the step) for the agent timeout is given up, even when its status still
// comes -- an agent that talks but does not hear the world (its inbound path broken) must not
// hold the whole fleet at the command timeout of every step. A given-up owner is waited for
// again when it answers a step; its status alone does not bring it back.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <vector>

#include "runtime/core/brain.h"

namespace firefleet::fire_server {

class AgentRoster {
 public:
  using Clock = std::chrono::steady_clock;
  using ParticipantId = std::array<std::uint8_t, 12>;

  AgentRoster(int agents, std::chrono::milliseconds silence);
  int agents() const { return static_cast<int>(slots_.size()); }

  // ---- admission (ids are in range: the caller checked the content) ----
  bool IsOwner(int id, const ParticipantId& from) const {
    const Slot& s = slots_[Index(id)];
    return s.bound && s.owner == from;
  }
  // An agent's status from `from`. Refused (false) when the id is owned by another participant
  // that is still waited for. Otherwise binds the id to `from` (`rejoined` when that replaced
  // another owner) and records readiness. A ready agent is waited for from its first status on,
  // and again after a rejoin (`taken_back` when the id had been given up); a given-up owner's
  // status does not bring it back (it must answer a step).
  struct StatusOutcome {
    bool accepted = false;
    bool rejoined = false;
    bool taken_back = false;
  };
  StatusOutcome OnStatus(int id, const ParticipantId& from, bool ready, Clock::time_point now);
  // Any sample from the owner (a status, a beacon or command of any step, a pose): it is there.
  void Heard(int id, Clock::time_point now) { slots_[Index(id)].last_heard = now; }
  // The owner answered a step (a command, its beacon of the step, a late command): waited for
  // (again). True when the agent had been given up, i.e. it is back.
  bool TakeBack(int id, Clock::time_point now);
  // Agents waited for that have not answered a step for longer than `timeout` (and have no
  // command in the current step): no longer waited for. Returns their ids.
  std::vector<int> GiveUpSilent(Clock::time_point now, std::chrono::milliseconds timeout);
  // The server itself did not run for `gap` (stopped, or starved of the CPU): nobody could be
  // heard meanwhile, so every silence is shortened by it (dds::StallWatch).
  void Pause(Clock::duration gap);

  bool bound(int id) const { return slots_[Index(id)].bound; }
  bool ready(int id) const { return slots_[Index(id)].ready; }
  bool alive(int id) const { return slots_[Index(id)].alive; }
  int ready_count() const;

  // ---- the current step's commands ----
  void StartStep();
  // The owner's valid command for the current step. False (and ignored) for a second one.
  bool SetCommand(int id, const core::Decision& d);
  bool has_command(int id) const { return slots_[Index(id)].has_command; }
  const core::Decision& command(int id) const { return slots_[Index(id)].command; }
  // Agents waited for whose command of the current step has not arrived.
  int MissingCommands() const;

 private:
  struct Slot {
    bool bound = false;  // an owner participant announced this id
    ParticipantId owner{};
    bool ready = false;     // the owner said its discovery is done
    bool alive = false;     // waited for in lock-step
    bool given_up = false;  // was waited for, then did not answer for longer than the timeout
    bool ever_ready = false;
    Clock::time_point last_answer{};  // when it last answered a step (or was bound)
    Clock::time_point last_heard{};   // when anything last came from the owner
    bool has_command = false;
    core::Decision command;
  };
  static std::size_t Index(int id) { return static_cast<std::size_t>(id); }
  std::chrono::milliseconds silence_;
  std::vector<Slot> slots_;
};

}  // namespace firefleet::fire_server
