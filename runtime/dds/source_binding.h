// Who may speak for what, in one mechanism: a Binding gives one thing (a topic a single node
// writes, an agent id's poses or beacons, a participant's agent id) to the first speaker heard
// and refuses every other while that owner keeps talking. It re-binds to another speaker only
// after the owner has been silent for `silence` -- a restarted node comes back as a new
// participant -- or never (Binding::Forever()). Its uses:
//   SourceBinding  a topic only one node writes (fire_server's camera, radio frame, fire alert,
//                  tick, forest and result; base_station's grants) -> the participant heard on
//                  it first. fire_server re-publishes its tick while it waits, and base_station
//                  its info, so that a live node is never silent for that long;
//   uav_agent      agent K's direct beacons and poses -> the participant first heard for K,
//                  re-bound after the peer timeout (poses bind only where K's beacon says K is:
//                  Binding::Open tells when a new speaker could take it);
//   ClaimTable     a participant -> the agent id it first spoke for, for good: a participant
//                  heard for a second id is a forger.
// DDS-free (participants are their 12-byte GUID prefixes), so it is unit tested without DDS.
//
// What this cannot stop without DDS Security: a rogue that is heard before the real node
// (it is bound first), a rogue that speaks while the real node is down, and a rogue that
// spoofs the real node's GUID prefix on the wire (docs/security.md).
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>

namespace firefleet::dds {

// A participant: its 12-byte GUID prefix.
using ParticipantId = std::array<std::uint8_t, 12>;

// The owner (a Speaker: a participant, an agent id) of one thing.
template <typename Speaker>
class Binding {
 public:
  using Clock = std::chrono::steady_clock;
  enum class Verdict { kBound, kAccepted, kRebound, kRefused };

  explicit Binding(std::chrono::milliseconds silence) : silence_(silence) {}
  // A binding that never passes to another speaker.
  static Binding Forever() {
    Binding b(std::chrono::milliseconds(0));
    b.forever_ = true;
    return b;
  }

  // A sample from `from` at `now`: accepted (kBound for the first one, kRebound when `from`
  // replaced a silent owner) or refused.
  Verdict Hear(const Speaker& from, Clock::time_point now) {
    if (!bound_) {
      Bind(from, now);
      return Verdict::kBound;
    }
    if (from == owner_) {
      last_ = now;
      return Verdict::kAccepted;
    }
    if (Open(now)) {
      Bind(from, now);
      return Verdict::kRebound;
    }
    return Verdict::kRefused;
  }
  static bool Accepted(Verdict v) { return v != Verdict::kRefused; }

  // True when a speaker heard at `now` would be bound: nobody is yet, or the owner has been
  // silent for longer than the silence.
  bool Open(Clock::time_point now) const {
    return !bound_ || (!forever_ && now - last_ > silence_);
  }
  bool bound() const { return bound_; }
  const Speaker& owner() const { return owner_; }
  Clock::time_point last_heard() const { return last_; }

 private:
  void Bind(const Speaker& from, Clock::time_point now) {
    bound_ = true;
    owner_ = from;
    last_ = now;
  }
  std::chrono::milliseconds silence_;
  bool forever_ = false;
  bool bound_ = false;
  Speaker owner_{};
  Clock::time_point last_{};
};

// Who may publish a topic that only one node writes: the participant first heard on it.
class SourceBinding : public Binding<ParticipantId> {
 public:
  using ParticipantId = dds::ParticipantId;
  using Binding::Binding;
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

// Which agent id each participant speaks for: per participant a Binding::Forever() of the id
// it first spoke for. An agent process speaks for one id, always the same (a restarted agent is
// a new participant), so a participant heard speaking for a second id is a forger: from then on
// everything it sends is dropped (Fast DDS 2.9 cannot ignore a participant:
// DomainParticipant::ignore_participant returns RETCODE_UNSUPPORTED).
class ClaimTable {
 public:
  using ParticipantId = dds::ParticipantId;
  enum class Verdict { kOk, kCaught, kBanned };  // kCaught: banned by this very sample

  Verdict Claim(const ParticipantId& from, int id) {
    Claimed& c = claims_.try_emplace(from).first->second;
    if (c.banned) return Verdict::kBanned;
    // A binding that never re-binds does not look at the time.
    if (Binding<int>::Accepted(c.id.Hear(id, Binding<int>::Clock::time_point{}))) {
      return Verdict::kOk;
    }
    c.banned = true;
    ++banned_;
    return Verdict::kCaught;
  }
  bool banned(const ParticipantId& from) const {
    const auto it = claims_.find(from);
    return it != claims_.end() && it->second.banned;
  }
  int banned_count() const { return banned_; }

 private:
  struct Claimed {
    Binding<int> id = Binding<int>::Forever();
    bool banned = false;
  };
  std::map<ParticipantId, Claimed> claims_;
  int banned_ = 0;
};

// The warning a node logs when ClaimTable catches a forger (Verdict::kCaught): `node` is the
// line's prefix ("fire_server", "uav_agent 3"), `id` the agent id it spoke for the second time.
inline std::string ForgerBannedLine(std::string_view node, long long id) {
  return std::string(node) + ": a participant spoke for agent " + std::to_string(id) +
         " after speaking for another agent: a forger; everything it sends is dropped from "
         "now on\n";
}

}  // namespace firefleet::dds
