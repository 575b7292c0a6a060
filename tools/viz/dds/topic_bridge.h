// The recorder's and replayer's view of DDS: every firefleet topic as opaque CDR bytes.
// A TopicTap holds one reader per topic, a TopicPlayer one writer per topic, both with the
// topic's own QoS (runtime/dds/topics.h) so that they match every node. DecodeSample turns stored
// bytes back into an IDL type. This is the only code of the viz tools that includes Fast DDS.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "runtime/dds/participant.h"
#include "runtime/dds/source_binding.h"
#include "runtime/dds/topics.h"

namespace firefleet::viz {

// A firefleet topic: its name and IDL type name.
struct TopicSpec {
  std::string name;
  std::string type;
};

// Every firefleet topic, in a fixed order (indices used by TopicTap and TopicPlayer).
const std::vector<TopicSpec>& AllTopics();
// Index of `name` in AllTopics(), or -1.
int TopicIndex(const std::string& name);

class Channel;

// Subscribes to every topic. Readers notify the participant's waker on data. Samples on the
// topics only fire_server or base_station writes are passed on only from the participant each is
// bound to (dds::OwnerBindings, as the agents do); the others are dropped and counted.
class TopicTap {
 public:
  // `depth` is the per-instance history of each reader (deep, so that a slow drain loses
  // nothing); reliability and durability follow each topic's QoS. A non-empty `only` subscribes
  // to those topic indices alone (firefleet topic echo). `any_source` passes every sample on,
  // forged or not (a forensic look at the wire).
  TopicTap(dds::Participant& participant, int depth, const std::vector<int>& only = {},
           bool any_source = false);
  ~TopicTap();

  // Takes every pending sample of every topic and calls `sink(topic, writer_guid, cdr)` for
  // each. Returns the number of samples taken.
  using Sink = std::function<void(int topic, const std::array<std::uint8_t, 16>& writer,
                                  const std::vector<std::uint8_t>& cdr)>;
  int Drain(const Sink& sink);
  // Writers currently matched on topic `topic`.
  int matched(int topic) const;
  // Samples dropped because they did not come from the topic's owner.
  long long refused() const { return owners_.refused(); }
  // Whether fire_server's topics are bound to a participant yet (its first tick, say, heard).
  bool server_bound() const { return owners_.bound(dds::OwnerBindings::Owner::kFireServer); }

 private:
  // Whether a sample of `topic` from `writer` comes from the participant the topic is bound to.
  bool FromOwner(int topic, const std::array<std::uint8_t, 16>& writer);

  std::vector<std::unique_ptr<Channel>> channels_;
  std::vector<dds::OwnerBindings::Owner> owner_of_;  // per topic index
  std::vector<bool> bind_only_;  // a keep-alive read only to bind its owner (not in `only`)
  bool any_source_;
  dds::OwnerBindings owners_;
};

// Publishes stored samples on every topic.
class TopicPlayer {
 public:
  // `depth` is each writer's per-instance history (deep, so that a fast replay does not
  // overwrite samples a reliable reader has not acknowledged yet).
  TopicPlayer(dds::Participant& participant, int depth);
  ~TopicPlayer();

  // Decodes `cdr` as the type of `topic` and writes it. Throws firefleet::Error when the bytes
  // do not decode. Returns false when Fast DDS refused the sample.
  bool Publish(int topic, const std::vector<std::uint8_t>& cdr);
  // Readers currently matched on topic `topic`.
  int matched(int topic) const;
  // Reliable topics: blocks until every matched reader acknowledged all samples of `topic`, or
  // `timeout_ms` passes. Returns false on timeout.
  bool WaitForAcks(int topic, int timeout_ms);

 private:
  std::vector<std::unique_ptr<Channel>> channels_;
};

// Decodes CDR bytes (with encapsulation, as stored in a recording) into `out`. Returns false
// when the bytes are not a valid T. Specialised for every IDL type in AllTopics().
template <typename T>
bool DecodeSample(const std::vector<std::uint8_t>& cdr, T* out);
// Encodes `sample` into CDR bytes with encapsulation (as a writer puts it on the wire).
template <typename T>
std::vector<std::uint8_t> EncodeSample(const T& sample);

}  // namespace firefleet::viz
