#include "tools/viz/dds/topic_bridge.h"

#include <algorithm>

#include "runtime/core/check.h"
#include "runtime/dds/cdr_codec.h"

namespace firefleet::viz {
namespace {

// Recorders and players use a deeper history than the nodes; everything else is the topic's QoS.
dds::TopicQos Deeper(dds::TopicQos q, int depth) {
  q.depth = std::max(q.depth, depth);
  return q;
}

}  // namespace

// One topic: its type support, and a reader or a writer.
class Channel {
 public:
  virtual ~Channel() = default;
  virtual int Drain(int topic, const TopicTap::Sink& sink) = 0;
  virtual bool Publish(const std::vector<std::uint8_t>& cdr) = 0;
  virtual int matched() const = 0;
  virtual bool WaitForAcks(int) { return true; }
};

namespace {

template <typename T>
class ReaderChannel final : public Channel {
 public:
  ReaderChannel(dds::Participant& p, const char* topic, dds::TopicQos qos,
                const std::string& partition)
      : codec_(dds::CdrCodec::For<T>()), reader_(p, topic, qos, partition) {}
  int Drain(int topic, const TopicTap::Sink& sink) override {
    int n = 0;
    dds::SampleMeta meta;
    while (reader_.Take(sample_, &meta)) {
      sink(topic, meta.writer_guid, codec_.Encode(&sample_));
      ++n;
    }
    return n;
  }
  bool Publish(const std::vector<std::uint8_t>&) override { return false; }
  int matched() const override { return reader_.matched(); }

 private:
  dds::CdrCodec codec_;  // for serializing taken samples
  dds::Reader<T> reader_;
  T sample_;
};

template <typename T>
class WriterChannel final : public Channel {
 public:
  WriterChannel(dds::Participant& p, const char* topic, dds::TopicQos qos,
                const std::string& partition)
      : codec_(dds::CdrCodec::For<T>()), writer_(p, topic, qos, partition) {}
  int Drain(int, const TopicTap::Sink&) override { return 0; }
  bool Publish(const std::vector<std::uint8_t>& cdr) override {
    FIREFLEET_THROW_UNLESS(codec_.Decode(cdr, &sample_), "corrupt ", codec_.type_name(),
                           " sample (", cdr.size(), " bytes)");
    return writer_.Write(sample_);
  }
  int matched() const override { return writer_.matched(); }
  bool WaitForAcks(int timeout_ms) override { return writer_.WaitForAcks(timeout_ms); }

 private:
  dds::CdrCodec codec_;
  dds::Writer<T> writer_;
  T sample_;
};

// The DDS partition the recorder and player use for a topic: every agent's camera partition for
// camera images, the default partition for the rest.
std::string PartitionOf(const char* topic) {
  return std::strcmp(topic, dds::kCameraTopic) == 0 ? dds::kAllCamerasPartition : "";
}

// Calls make.template operator()<T>(name, qos) for every topic, in AllTopics() order (new topics
// go at the end: recordings name their topics, but keep the order stable anyway).
template <typename Make>
void ForEachTopic(Make&& make) {
  make.template operator()<msg::WorldTick>(dds::kTickTopic, dds::kTickQos);
  make.template operator()<msg::ForestFrame>(dds::kForestTopic, dds::kForestQos);
  make.template operator()<msg::EpisodeResult>(dds::kResultTopic, dds::kResultQos);
  make.template operator()<msg::CameraImage>(dds::kCameraTopic, dds::kCameraQos);
  make.template operator()<msg::FireAlert>(dds::kFireAlertTopic, dds::kFireAlertQos);
  make.template operator()<msg::Beacon>(dds::kBeaconTopic, dds::kBeaconQos);
  // Commands: the writers' durability; a reader with the server's deeper history.
  make.template operator()<msg::AgentCommand>(dds::kCommandTopic, dds::kCommandReaderQos);
  make.template operator()<msg::AgentStatus>(dds::kStatusTopic, dds::kStatusQos);
  make.template operator()<msg::RefillRequest>(dds::kRefillRequestTopic, dds::kRefillQos);
  make.template operator()<msg::RefillGrant>(dds::kRefillGrantTopic, dds::kRefillQos);
  make.template operator()<msg::StationInfo>(dds::kStationInfoTopic, dds::kStationInfoQos);
  make.template operator()<msg::RadioFrame>(dds::kRadioFrameTopic, dds::kRadioFrameQos);
  make.template operator()<msg::RobotPose>(dds::kPoseTopic, dds::kPoseQos);
}

}  // namespace

const std::vector<TopicSpec>& AllTopics() {
  static const std::vector<TopicSpec> kTopics = [] {
    std::vector<TopicSpec> v;
    ForEachTopic([&]<typename T>(const char* name, dds::TopicQos) {
      v.push_back({name, dds::CdrCodec::For<T>().type_name()});
    });
    return v;
  }();
  return kTopics;
}

int TopicIndex(const std::string& name) {
  const std::vector<TopicSpec>& all = AllTopics();
  for (size_t i = 0; i < all.size(); ++i) {
    if (all[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

namespace {

dds::OwnerBindings::Owner OwnerOf(const std::string& topic) {
  using O = dds::OwnerBindings::Owner;
  for (const char* t : {dds::kCameraTopic, dds::kRadioFrameTopic, dds::kFireAlertTopic,
                        dds::kTickTopic, dds::kForestTopic, dds::kResultTopic}) {
    if (topic == t) return O::kFireServer;
  }
  if (topic == dds::kRefillGrantTopic || topic == dds::kStationInfoTopic) return O::kBaseStation;
  return O::kNone;
}

}  // namespace

TopicTap::TopicTap(dds::Participant& participant, int depth, const std::vector<int>& only,
                   bool any_source)
    : any_source_(any_source), owners_(dds::kServerSilence, dds::kStationSilence) {
  // Whether a shown topic is one `owner` writes.
  const auto shows_owned_by = [&](dds::OwnerBindings::Owner owner) {
    return std::any_of(only.begin(), only.end(),
                       [&](int i) { return OwnerOf(AllTopics()[i].name) == owner; });
  };
  ForEachTopic([&]<typename T>(const char* name, dds::TopicQos qos) {
    const int index = static_cast<int>(channels_.size());
    owner_of_.push_back(OwnerOf(name));
    const bool wanted = only.empty() || std::find(only.begin(), only.end(), index) != only.end();
    // The owners' keep-alives (fire_server's tick, base_station's info) bind their topics even
    // when only another of them is shown: without them `topic echo` of the result would bind
    // whoever sent a result first. (Not read when no shown topic is that owner's.)
    const bool keep_alive = !any_source &&
                            (std::string(name) == dds::kTickTopic ||
                             std::string(name) == dds::kStationInfoTopic) &&
                            shows_owned_by(owner_of_.back());
    bind_only_.push_back(!wanted && keep_alive);
    if (!wanted && !keep_alive) {
      channels_.push_back(nullptr);
      return;
    }
    channels_.push_back(
        std::make_unique<ReaderChannel<T>>(participant, name, Deeper(qos, depth), PartitionOf(name)));
  });
}

TopicTap::~TopicTap() = default;

bool TopicTap::FromOwner(int topic, const std::array<std::uint8_t, 16>& writer) {
  dds::OwnerBindings::ParticipantId from;
  std::copy_n(writer.begin(), from.size(), from.begin());  // the GUID prefix
  return owners_.Accept(owner_of_[topic], from, dds::OwnerBindings::Clock::now());
}

int TopicTap::Drain(const Sink& sink) {
  const Sink owned = [&](int topic, const std::array<std::uint8_t, 16>& writer,
                         const std::vector<std::uint8_t>& cdr) {
    if (FromOwner(topic, writer)) sink(topic, writer, cdr);
  };
  const Sink bind_only = [&](int topic, const std::array<std::uint8_t, 16>& writer,
                             const std::vector<std::uint8_t>&) { FromOwner(topic, writer); };
  int n = 0;
  for (size_t i = 0; i < channels_.size(); ++i) {
    if (!channels_[i]) continue;
    if (bind_only_[i]) {
      channels_[i]->Drain(static_cast<int>(i), bind_only);
    } else {
      n += channels_[i]->Drain(static_cast<int>(i), any_source_ ? sink : owned);
    }
  }
  return n;
}

int TopicTap::matched(int topic) const {
  const std::unique_ptr<Channel>& c = channels_.at(topic);
  return c ? c->matched() : 0;
}

TopicPlayer::TopicPlayer(dds::Participant& participant, int depth) {
  ForEachTopic([&]<typename T>(const char* name, dds::TopicQos qos) {
    channels_.push_back(
        std::make_unique<WriterChannel<T>>(participant, name, Deeper(qos, depth), PartitionOf(name)));
  });
}

TopicPlayer::~TopicPlayer() = default;

bool TopicPlayer::Publish(int topic, const std::vector<std::uint8_t>& cdr) {
  FIREFLEET_THROW_UNLESS(topic >= 0 && topic < static_cast<int>(channels_.size()),
                         "unknown topic index ", topic);
  return channels_[topic]->Publish(cdr);
}

int TopicPlayer::matched(int topic) const { return channels_.at(topic)->matched(); }

bool TopicPlayer::WaitForAcks(int topic, int timeout_ms) {
  return channels_.at(topic)->WaitForAcks(timeout_ms);
}

#define FIREFLEET_VIZ_CODEC(T)                                                     \
  template <>                                                                      \
  bool DecodeSample<msg::T>(const std::vector<std::uint8_t>& cdr, msg::T* out) {   \
    static thread_local const dds::CdrCodec codec = dds::CdrCodec::For<msg::T>(); \
    return codec.Decode(cdr, out);                                                 \
  }                                                                                \
  template <>                                                                      \
  std::vector<std::uint8_t> EncodeSample<msg::T>(const msg::T& sample) {           \
    static thread_local const dds::CdrCodec codec = dds::CdrCodec::For<msg::T>(); \
    return codec.Encode(&sample);                                                  \
  }

FIREFLEET_VIZ_CODEC(WorldTick)
FIREFLEET_VIZ_CODEC(ForestFrame)
FIREFLEET_VIZ_CODEC(EpisodeResult)
FIREFLEET_VIZ_CODEC(CameraImage)
FIREFLEET_VIZ_CODEC(FireAlert)
FIREFLEET_VIZ_CODEC(Beacon)
FIREFLEET_VIZ_CODEC(AgentCommand)
FIREFLEET_VIZ_CODEC(AgentStatus)
FIREFLEET_VIZ_CODEC(RefillRequest)
FIREFLEET_VIZ_CODEC(RefillGrant)
FIREFLEET_VIZ_CODEC(StationInfo)
FIREFLEET_VIZ_CODEC(RadioFrame)
FIREFLEET_VIZ_CODEC(RobotPose)

#undef FIREFLEET_VIZ_CODEC

}  // namespace firefleet::viz
