// Who may publish a topic that only one node writes (fire_server's camera, radio frame, fire
// alert, tick, forest and result; base_station's grants). A reader binds the topic to the first
// participant it hears on it and accepts samples only from that one. It re-binds to another
// participant only after the bound one has been silent for `timeout` -- a restarted node comes
// back as a new participant. fire_server re-publishes its tick while it waits, and base_station
// its info, so that a live node is never silent for that long. DDS-free (participants are their
// 12-byte GUID prefixes), so it is unit tested without DDS.
//
// What this cannot stop without DDS Security: a rogue that is heard before the real node
// (it is bound first), a rogue that speaks while the real node is down, and a rogue that
// spoofs the real node's GUID prefix on the wire (docs/security.md).
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <map>

namespace firefleet::dds {

class SourceBinding {
 public:
  using Clock = std::chrono::steady_clock;
  using ParticipantId = std::array<std::uint8_t, 12>;
  enum class Verdict { kBound, kAccepted, kRebound, kRefused };

  explicit SourceBinding(std::chrono::milliseconds timeout) : timeout_(timeout) {}

  // A sample from `from` at `now`: accepted (kBound for the first one, kRebound when `from`
  // replaced a silent owner) or refused.
  Verdict Hear(const ParticipantId& from, Clock::time_point now) {
    if (!bound_) {
      Bind(from, now);
      return Verdict::kBound;
    }
    if (from == owner_) {
      last_ = now;
      return Verdict::kAccepted;
    }
    if (now - last_ > timeout_) {
      Bind(from, now);
      return Verdict::kRebound;
    }
    return Verdict::kRefused;
  }
  static bool Accepted(Verdict v) { return v != Verdict::kRefused; }

  bool bound() const { return bound_; }
  const ParticipantId& owner() const { return owner_; }
  Clock::time_point last_heard() const { return last_; }

 private:
  void Bind(const ParticipantId& from, Clock::time_point now) {
    bound_ = true;
    owner_ = from;
    last_ = now;
  }
  std::chrono::milliseconds timeout_;
  bool bound_ = false;
  ParticipantId owner_{};
  Clock::time_point last_{};
};

// The tools' guard (monitor, recorder, bridge, topic echo): they subscribe to every topic, so
// they hold one SourceBinding per node that alone writes a topic -- fire_server (camera, radio
// frame, fire alert, tick, forest, result) and base_station (grants, info) -- with the same
// silences as the nodes, and count what they refuse.
class OwnerBindings {
 public:
  using Clock = SourceBinding::Clock;
  using ParticipantId = SourceBinding::ParticipantId;
  enum class Owner { kNone, kFireServer, kBaseStation };

  OwnerBindings(std::chrono::milliseconds server_silence,
                std::chrono::milliseconds station_silence)
      : server_(server_silence), station_(station_silence) {}

  // Whether a sample from `from` on a topic that `owner` writes may be used. kNone: a topic
  // that many participants write (agents' topics), always accepted here.
  bool Accept(Owner owner, const ParticipantId& from, Clock::time_point now) {
    if (owner == Owner::kNone) return true;
    SourceBinding& b = owner == Owner::kFireServer ? server_ : station_;
    const SourceBinding::Verdict v = b.Hear(from, now);
    if (SourceBinding::Accepted(v)) return true;
    ++refused_;
    return false;
  }
  long long refused() const { return refused_; }
  // Whether `owner`'s topics are bound to a participant yet.
  bool bound(Owner owner) const {
    return owner == Owner::kFireServer ? server_.bound()
                                       : owner == Owner::kBaseStation && station_.bound();
  }

 private:
  SourceBinding server_;
  SourceBinding station_;
  long long refused_ = 0;
};

// Which agent id each participant speaks for. An agent process speaks for one id, always the
// same (a restarted agent is a new participant), so a participant heard speaking for a second
// id is a forger: from then on everything it sends is dropped (Fast DDS 2.9 cannot ignore a
// participant: DomainParticipant::ignore_participant returns RETCODE_UNSUPPORTED).
class ClaimTable {
 public:
  using ParticipantId = SourceBinding::ParticipantId;
  enum class Verdict { kOk, kCaught, kBanned };  // kCaught: banned by this very sample

  Verdict Claim(const ParticipantId& from, int id) {
    auto [it, fresh] = first_id_.emplace(from, id);
    if (fresh || it->second == id) return Verdict::kOk;
    if (it->second == kBannedId) return Verdict::kBanned;
    it->second = kBannedId;
    ++banned_;
    return Verdict::kCaught;
  }
  bool banned(const ParticipantId& from) const {
    const auto it = first_id_.find(from);
    return it != first_id_.end() && it->second == kBannedId;
  }
  int banned_count() const { return banned_; }

 private:
  static constexpr int kBannedId = -1;
  std::map<ParticipantId, int> first_id_;
  int banned_ = 0;
};

}  // namespace firefleet::dds
