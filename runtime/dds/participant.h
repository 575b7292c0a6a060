// A Fast DDS DomainParticipant created from an XML profile, and the typed RAII writer and reader
// the nodes use. Only the .cc files of runtime/dds include the Fast DDS DCPS API; the nodes see
// the generated IDL types and these wrappers.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "runtime/dds/waker.h"

namespace firefleet::dds {
class FaultControl;
}  // namespace firefleet::dds

namespace eprosima::fastdds::dds {
class TopicDataType;
}  // namespace eprosima::fastdds::dds

namespace firefleet::dds {

// The default profile file (local traffic only: UDP on 127.0.0.1): $FIREFLEET_DDS_PROFILE, else
// for an installed binary /etc/firefleet/firefleet_local.xml, else the shipped
// /usr/share/firefleet/profiles/firefleet_local.xml, else (run from a build) the source tree's
// deploy/profiles/firefleet_local.xml (runtime/core/data_paths.h).
std::string DefaultProfileFile();
// Name of the participant profile every node uses unless told otherwise.
inline constexpr const char* kDefaultProfileName = "firefleet_local";

struct ParticipantOptions {
  int domain_id = 0;                                // DDS domain, 0..232
  std::string profile_file;                         // empty = $FIREFLEET_DDS_PROFILE or default
  std::string profile_name = kDefaultProfileName;   // <participant profile_name=...>
  std::string name = "firefleet";                   // participant name seen by monitors
  std::string faults;  // fault-injection spec (runtime/dds/fault_transport.h); "" = $FIREFLEET_FAULTS
  // DDS Security (runtime/dds/security.h) is on when `secure` is set, `security_dir` is given
  // or $FIREFLEET_SECURITY_DIR is set; the identities come from `security_dir` (the directory
  // make-security.sh wrote), else from $FIREFLEET_SECURITY_DIR.
  bool secure = false;
  std::string security_dir;
  // "HOST:PORT": discover through the Fast DDS Discovery Server with id 0 there (a CLIENT)
  // instead of the profile's discovery; "" = the profile's.
  std::string discovery_server;
  // The identity this participant authenticates as, and whose writer partition it uses; "" =
  // IdentityForName(name) (fire_server, base_station, agent_K for uav_agent_K, observer).
  std::string identity;
  // The DDS partition of this participant's writers; unset = WriterPartitionFor(identity).
  // Tests only: an honest node never overrides it.
  std::optional<std::string> writer_partition;
  // ROS 2's DDS names (--ros2-names): every topic as "rt/" + its name (rt/firefleet/world/tick)
  // and every type as ROS 2's middleware names the type of a .msg of package firefleet_msgs
  // (firefleet_msgs::msg::dds_::WorldTick_); the CDR bytes are the same. Every process of a
  // fleet must agree (launch passes it on).
  bool ros2_names = false;
};

// Checks, without creating a participant, the files a participant with `options` will read:
// the profile file loads and holds the profile, the faults spec parses, and the security
// directory (when one is given) is a directory. Throws firefleet::Error with the same line a
// node would give. (For supervisors: check once before starting a fleet.)
void CheckParticipantFiles(const ParticipantOptions& options);

// The names a topic and its type have on the wire: as given, or ROS 2's (ros2_names).
std::string WireTopicName(const std::string& name, bool ros2_names);
std::string WireTypeName(const std::string& idl_type, bool ros2_names);

// `options` with the participant name set to `name` (what monitors see).
inline ParticipantOptions Named(ParticipantOptions options, std::string name) {
  options.name = std::move(name);
  return options;
}

// QoS of one topic, applied identically to its writers and readers.
struct TopicQos {
  bool reliable = true;
  bool transient_local = false;  // late joiners get the last `depth` samples per instance
  int depth = 1;                 // KEEP_LAST depth per instance (per key)
  // Reliable writers: a heartbeat period of 5 ms instead of 100 ms, so that matched readers
  // acknowledge a sample within a few milliseconds. For writers whose acknowledgements someone
  // waits for (fire_server's lock-step with --wait-for-viewers). The writer heartbeats only
  // while a sample is unacknowledged, so an idle writer costs nothing more.
  bool prompt_acks = false;
};

// Who sent a sample: the writer's GUID, whose first 12 bytes name its participant.
struct SampleMeta {
  std::array<std::uint8_t, 16> writer_guid{};
  // True when the receiving participant runs DDS Security: the writer was authenticated and
  // its partition checked against its signed permissions.
  bool secure = false;
  // K when the writer publishes in partition "agent_K" only, else -1 (see security.h).
  int sender_agent = -1;
  // The 12-byte GUID prefix of the writing participant.
  std::array<std::uint8_t, 12> participant() const {
    std::array<std::uint8_t, 12> p{};
    for (int i = 0; i < 12; ++i) p[i] = writer_guid[i];
    return p;
  }
};

// Whether a sample may speak for agent `agent_id`. Without security always true (the nodes'
// own owner binding is all there is); with security only when the writer's access-controlled
// partition is "agent_<agent_id>", i.e. it was written by the holder of agent_<agent_id>'s
// identity.
inline bool MaySpeakFor(const SampleMeta& meta, std::int64_t agent_id) {
  return !meta.secure || meta.sender_agent == agent_id;
}

// A writer or reader of another participant, as DDS discovery announced it (firefleet topic).
struct DiscoveredEndpoint {
  std::array<std::uint8_t, 16> guid{};  // its participant's 12-byte prefix, then its entity id
  bool writer = false;                  // a DataWriter (else a DataReader)
  std::string topic, type;
  bool reliable = false, transient_local = false;
  std::vector<std::string> partitions;
  std::string participant;  // the participant's name ("" until it is known)
};

class Participant {
 public:
  // Loads the profile file and creates the participant on `options.domain_id`. Throws
  // firefleet::Error when the file or profile cannot be used: Fast DDS's stock profile
  // (multicast on every interface) is never used as a fallback.
  explicit Participant(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  // Readers of this participant notify this waker when data or a match arrives.
  Waker& waker() { return waker_; }
  int domain_id() const { return domain_id_; }
  // Whether DDS Security is on, and the identity used (also without security).
  bool secure() const { return secure_; }
  const std::string& identity() const { return identity_; }
  // Every remote writer and reader discovered and not removed since (their participant left or
  // deleted them), in no particular order. Thread-safe.
  std::vector<DiscoveredEndpoint> Discovered() const;
  // The fault transports of this participant (null when no faults are injected).
  const std::shared_ptr<FaultControl>& faults() const { return faults_; }

  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  int domain_id_;
  bool secure_ = false;
  std::string identity_;
  Waker waker_;
  std::shared_ptr<FaultControl> faults_;
  std::unique_ptr<Impl> impl_;
};

// Makes the generated type support of message type T (specialised in topics.cc for each IDL
// struct). The caller owns the result (it is handed to a TypeSupport).
template <typename T>
eprosima::fastdds::dds::TopicDataType* NewTopicType();

// Type-erased writer; use Writer<T>.
class WriterBase {
 public:
  // A non-empty `partition` puts the writer in that DDS partition (its own Publisher).
  WriterBase(Participant& participant, eprosima::fastdds::dds::TopicDataType* type,
             const std::string& topic, const TopicQos& qos, const std::string& partition = "");
  ~WriterBase();
  WriterBase(const WriterBase&) = delete;
  WriterBase& operator=(const WriterBase&) = delete;

  // Number of readers currently matched.
  int matched() const;
  // Reliable writers: blocks until every matched reader acknowledged what was written, or
  // `timeout_ms` passes. Returns false on timeout.
  bool WaitForAcks(int timeout_ms);

 protected:
  bool WriteRaw(const void* sample);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Type-erased reader; use Reader<T>.
class ReaderBase {
 public:
  // A non-empty `partition` (wildcards allowed, e.g. "camera_*") puts the reader in that DDS
  // partition (its own Subscriber): it matches only writers of a matching partition. (No content
  // filters: they need XTypes type objects, whose generated code cost a registry lookup on every
  // message constructed; docs/perf.md.)
  ReaderBase(Participant& participant, eprosima::fastdds::dds::TopicDataType* type,
             const std::string& topic, const TopicQos& qos, const std::string& partition = "");
  ~ReaderBase();
  ReaderBase(const ReaderBase&) = delete;
  ReaderBase& operator=(const ReaderBase&) = delete;

  // Number of writers currently matched.
  int matched() const;

  // Wake-up batching. By default every arriving sample notifies the participant's waker. A node
  // that waits for `n` more samples of this reader calls ResetArrivals() before draining it and
  // NotifyAfter(n) after: the waker is then notified only when the n-th sample since the reset
  // has arrived (or at once, if it already has), so the node's thread wakes once instead of n
  // times. Samples that arrive between the reset and the drain are counted and taken, which can
  // only wake the node early. NotifyAfter(1) restores one wake-up per sample.
  void ResetArrivals();
  void NotifyAfter(int n);

 protected:
  bool TakeRaw(void* sample, SampleMeta* meta);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A DataWriter of IDL type T on `topic`; deleted with this object.
template <typename T>
class Writer : public WriterBase {
 public:
  Writer(Participant& participant, const std::string& topic, const TopicQos& qos,
         const std::string& partition = "")
      : WriterBase(participant, NewTopicType<T>(), topic, qos, partition) {}
  // Returns false when Fast DDS refused the sample (e.g. history full).
  bool Write(const T& sample) { return WriteRaw(&sample); }
};

// A DataReader of IDL type T on `topic`; deleted with this object.
template <typename T>
class Reader : public ReaderBase {
 public:
  Reader(Participant& participant, const std::string& topic, const TopicQos& qos,
         const std::string& partition = "")
      : ReaderBase(participant, NewTopicType<T>(), topic, qos, partition) {}
  // Takes the next valid sample, if any (non-blocking). `meta` may be null.
  bool Take(T& sample, SampleMeta* meta = nullptr) { return TakeRaw(&sample, meta); }
};

}  // namespace firefleet::dds
