#include "runtime/dds/participant.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>

#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/SubscriberQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastrtps/utils/IPLocator.h>

#include "runtime/core/check.h"
#include "runtime/core/data_paths.h"
#include "runtime/dds/fault_transport.h"
#include "runtime/dds/security.h"

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::types::ReturnCode_t;

namespace firefleet::dds {

std::string DefaultProfileFile() {
  if (const char* env = std::getenv("FIREFLEET_DDS_PROFILE"); env != nullptr && *env != '\0') {
    return env;
  }
  // The operator's copy in /etc/firefleet (a Debian conffile), the shipped one, the source tree.
  const std::string etc = core::InstalledConfigDir();
  const std::string share = core::InstalledDataDir();
  return core::FindDataFile({etc.empty() ? "" : etc + "/firefleet_local.xml",
                             share.empty() ? "" : share + "/profiles/firefleet_local.xml"},
                            "deploy/profiles/firefleet_local.xml");
}

using Guid16 = std::array<std::uint8_t, 16>;

// Discovery of remote writers: which partition each one publishes in (for MaySpeakFor), and
// participants that failed DDS Security authentication (logged).
class DiscoveryListener : public fdds::DomainParticipantListener {
 public:
  explicit DiscoveryListener(std::string who) : who_(std::move(who)) {}

  // Fast DDS announces a remote writer (PDP::addWriterProxyData) before it pairs it with any
  // local reader, so every sample a reader takes comes from a writer already recorded here.
  // With access control on, a writer is paired only when its signed permissions allow its
  // partitions; a later QoS change is not re-checked by Fast DDS 2.9, so a writer whose
  // partitions change is distrusted from then on (-2).
  void on_publisher_discovery(fdds::DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::WriterDiscoveryInfo;
    if (info.status == Info::REMOVED_WRITER) {
      std::lock_guard<std::mutex> lock(mutex_);
      endpoints_.erase(GuidOf(info.info.guid()));
      return;
    }
    if (info.status != Info::DISCOVERED_WRITER && info.status != Info::CHANGED_QOS_WRITER) return;
    const auto& names = info.info.m_qos.m_partition.getNames();
    const int agent = names.size() == 1 ? AgentOfPartition(names[0]) : -1;
    const Guid16 guid = GuidOf(info.info.guid());
    std::lock_guard<std::mutex> lock(mutex_);
    auto [it, inserted] = writer_agent_.emplace(guid, agent);
    if (!inserted && it->second != agent) it->second = -2;
    Remember(guid, true, info.info.topicName().to_string(), info.info.typeName().to_string(),
             info.info.m_qos.m_reliability.kind == fdds::RELIABLE_RELIABILITY_QOS,
             info.info.m_qos.m_durability.kind == fdds::TRANSIENT_LOCAL_DURABILITY_QOS, names);
  }

  // Readers are only kept for the endpoint list.
  void on_subscriber_discovery(fdds::DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::ReaderDiscoveryInfo;
    const Guid16 guid = GuidOf(info.info.guid());
    std::lock_guard<std::mutex> lock(mutex_);
    if (info.status == Info::REMOVED_READER) {
      endpoints_.erase(guid);
      return;
    }
    Remember(guid, false, info.info.topicName().to_string(), info.info.typeName().to_string(),
             info.info.m_qos.m_reliability.kind == fdds::RELIABLE_RELIABILITY_QOS,
             info.info.m_qos.m_durability.kind == fdds::TRANSIENT_LOCAL_DURABILITY_QOS,
             info.info.m_qos.m_partition.getNames());
  }

  // Participant names for the endpoint list; a participant that leaves takes its endpoints.
  void on_participant_discovery(fdds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    std::array<std::uint8_t, 12> prefix{};
    for (int i = 0; i < 12; ++i) prefix[i] = info.info.m_guid.guidPrefix.value[i];
    std::lock_guard<std::mutex> lock(mutex_);
    if (info.status == Info::REMOVED_PARTICIPANT || info.status == Info::DROPPED_PARTICIPANT) {
      participant_names_.erase(prefix);
      std::erase_if(endpoints_, [&](const auto& e) {
        return std::equal(prefix.begin(), prefix.end(), e.first.begin());
      });
      return;
    }
    participant_names_[prefix] = info.info.m_participantName.to_string();
  }

  std::vector<DiscoveredEndpoint> Endpoints() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<DiscoveredEndpoint> out;
    out.reserve(endpoints_.size());
    for (const auto& [guid, e] : endpoints_) {
      out.push_back(e);
      std::array<std::uint8_t, 12> prefix{};
      std::copy(guid.begin(), guid.begin() + 12, prefix.begin());
      if (auto it = participant_names_.find(prefix); it != participant_names_.end()) {
        out.back().participant = it->second;
      }
    }
    return out;
  }

  void onParticipantAuthentication(
      fdds::DomainParticipant*,
      eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
    using Info = eprosima::fastrtps::rtps::ParticipantAuthenticationInfo;
    if (info.status != Info::UNAUTHORIZED_PARTICIPANT) return;
    const int n = ++unauthorized_;
    if (n <= 5) {
      std::fprintf(stderr, "%s: DDS security: rejected a participant that failed authentication%s\n",
                   who_.c_str(), n == 5 ? " (no more such lines)" : "");
    }
  }

  // The agent id of the writer's partition (-1: none or unknown writer).
  int SenderAgent(const Guid16& writer) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = writer_agent_.find(writer);
    return it == writer_agent_.end() ? -1 : it->second;
  }

 private:
  static Guid16 GuidOf(const eprosima::fastrtps::rtps::GUID_t& g) {
    Guid16 guid{};
    for (int i = 0; i < 12; ++i) guid[i] = g.guidPrefix.value[i];
    for (int i = 0; i < 4; ++i) guid[12 + i] = g.entityId.value[i];
    return guid;
  }
  // Records an endpoint for Endpoints(); the caller holds mutex_.
  void Remember(const Guid16& guid, bool writer, std::string topic, std::string type, bool reliable,
                bool transient_local, std::vector<std::string> partitions) {
    DiscoveredEndpoint& e = endpoints_[guid];
    e.guid = guid;
    e.writer = writer;
    e.topic = std::move(topic);
    e.type = std::move(type);
    e.reliable = reliable;
    e.transient_local = transient_local;
    e.partitions = std::move(partitions);
  }

  std::string who_;
  std::mutex mutex_;
  std::map<Guid16, int> writer_agent_;
  std::map<Guid16, DiscoveredEndpoint> endpoints_;
  std::map<std::array<std::uint8_t, 12>, std::string> participant_names_;
  std::atomic<int> unauthorized_{0};
};

struct Participant::Impl {
  Impl(const std::string& who, bool ros2) : discovery(who), ros2_names(ros2) {}
  DiscoveryListener discovery;
  bool ros2_names = false;
  bool secure = false;
  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* publisher = nullptr;
  fdds::Subscriber* subscriber = nullptr;
  std::mutex mutex;
  std::map<std::string, fdds::Topic*> topics;

  // The topic `name` of type `type` (registered on first use). Takes ownership of `type`.
  // With ros2_names the topic and the type get ROS 2's names (WireTopicName, WireTypeName).
  fdds::Topic* GetTopic(const std::string& name, fdds::TopicDataType* type) {
    if (ros2_names) type->setName(WireTypeName(type->getName(), true).c_str());
    fdds::TypeSupport support(type);
    std::lock_guard<std::mutex> lock(mutex);
    auto it = topics.find(name);
    if (it != topics.end()) {
      FIREFLEET_THROW_UNLESS(it->second->get_type_name() == support.get_type_name(), "topic ",
                             name, " used with types ", it->second->get_type_name(), " and ",
                             support.get_type_name());
      return it->second;
    }
    if (participant->find_type(support.get_type_name()).empty()) {
      FIREFLEET_THROW_UNLESS(support.register_type(participant) == ReturnCode_t::RETCODE_OK,
                             "cannot register DDS type ", support.get_type_name());
    }
    fdds::Topic* topic = participant->create_topic(WireTopicName(name, ros2_names),
                                                   support.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    FIREFLEET_THROW_UNLESS(topic != nullptr, "cannot create DDS topic ", name);
    topics[name] = topic;
    return topic;
  }
};

std::string WireTopicName(const std::string& name, bool ros2_names) {
  return ros2_names ? "rt/" + name : name;
}

std::string WireTypeName(const std::string& idl_type, bool ros2_names) {
  if (!ros2_names) return idl_type;
  // firefleet::msg::WorldTick -> firefleet_msgs::msg::dds_::WorldTick_ (rosidl's DDS type name).
  const size_t colon = idl_type.rfind("::");
  const std::string short_name = colon == std::string::npos ? idl_type : idl_type.substr(colon + 2);
  return "firefleet_msgs::msg::dds_::" + short_name + "_";
}

namespace {

// Makes `qos` a CLIENT of the Discovery Server with id 0 at "HOST:PORT" (an IPv4 address).
void UseDiscoveryServer(const std::string& address, fdds::DomainParticipantQos& qos) {
  namespace rtps = eprosima::fastrtps::rtps;
  const size_t colon = address.rfind(':');
  FIREFLEET_THROW_UNLESS(colon != std::string::npos && colon > 0,
                         "--discovery-server wants HOST:PORT, got '", address, "'");
  const std::string host = address.substr(0, colon);
  const std::string port_text = address.substr(colon + 1);
  int port = 0;
  try {
    size_t used = 0;
    port = std::stoi(port_text, &used);
    if (used != port_text.size()) port = 0;
  } catch (const std::exception&) {
    port = 0;
  }
  FIREFLEET_THROW_UNLESS(port >= 1 && port <= 65535, "--discovery-server: bad port in '",
                         address, "'");
  FIREFLEET_THROW_UNLESS(rtps::IPLocator::isIPv4(host), "--discovery-server: '", host,
                         "' is not an IPv4 address");
  rtps::RemoteServerAttributes server;
  FIREFLEET_THROW_UNLESS(rtps::get_server_client_default_guidPrefix(0, server.guidPrefix),
                         "no default GUID prefix for discovery server 0");
  rtps::Locator_t locator;
  locator.kind = LOCATOR_KIND_UDPv4;
  rtps::IPLocator::setIPv4(locator, host);
  locator.port = static_cast<std::uint32_t>(port);
  server.metatrafficUnicastLocatorList.push_back(locator);
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  discovery.discoveryProtocol = rtps::DiscoveryProtocol_t::CLIENT;
  discovery.m_DiscoveryServers.clear();
  discovery.m_DiscoveryServers.push_back(server);
}

}  // namespace

namespace {

// The profile's participant QoS (the secure default profile for a secure participant).
// `profile_name`: set to the profile used.
fdds::DomainParticipantQos ProfileQos(const ParticipantOptions& options,
                                      const std::string& security_dir,
                                      std::string* profile_name_out = nullptr) {
  const std::string file =
      options.profile_file.empty() ? DefaultProfileFile() : options.profile_file;
  // A missing file gets one line (Fast DDS's parser would log three of its own first).
  FIREFLEET_THROW_UNLESS(std::ifstream(file).good(), "cannot read Fast DDS profile file '", file,
                         "' (pass --profile FILE or set FIREFLEET_DDS_PROFILE)");
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  FIREFLEET_THROW_UNLESS(factory->load_XML_profiles_file(file) == ReturnCode_t::RETCODE_OK,
                         "cannot load Fast DDS profile file '", file,
                         "' (pass --profile FILE or set FIREFLEET_DDS_PROFILE)");
  FIREFLEET_THROW_UNLESS(!options.secure || !security_dir.empty(),
                         "--secure needs --security-dir DIR (or $FIREFLEET_SECURITY_DIR); make "
                         "DIR with deploy/security/make-security.sh DIR AGENTS");
  // Secure participants avoid the shared-memory transport (security.h).
  const std::string profile_name =
      !security_dir.empty() && options.profile_name == kDefaultProfileName
          ? kSecureDefaultProfileName
          : options.profile_name;
  fdds::DomainParticipantQos qos;
  FIREFLEET_THROW_UNLESS(
      factory->get_participant_qos_from_profile(profile_name, qos) == ReturnCode_t::RETCODE_OK,
      "no participant profile '", profile_name, "' in '", file, "'");
  if (profile_name_out != nullptr) *profile_name_out = profile_name;
  return qos;
}

}  // namespace

void CheckParticipantFiles(const ParticipantOptions& options) {
  FIREFLEET_THROW_UNLESS(options.domain_id >= 0 && options.domain_id <= 232,
                         "DDS domain id must be in [0, 232], got ", options.domain_id);
  const std::string security_dir = SecurityDirFromFlagOrEnv(options.security_dir);
  std::error_code ec;
  FIREFLEET_THROW_UNLESS(security_dir.empty() || !std::filesystem::exists(security_dir, ec) ||
                             std::filesystem::is_directory(security_dir, ec),
                         "--security-dir '", security_dir, "' is not a directory");
  ProfileQos(options, security_dir);
  FaultSpecFromFlagOrEnv(options.faults);
}

Participant::Participant(const ParticipantOptions& options)
    : domain_id_(options.domain_id),
      identity_(options.identity.empty() ? IdentityForName(options.name) : options.identity),
      impl_(std::make_unique<Impl>(options.name, options.ros2_names)) {
  FIREFLEET_THROW_UNLESS(options.domain_id >= 0 && options.domain_id <= 232,
                         "DDS domain id must be in [0, 232], got ", options.domain_id);
  const std::string security_dir = SecurityDirFromFlagOrEnv(options.security_dir);
  std::string profile_name;
  fdds::DomainParticipantQos qos = ProfileQos(options, security_dir, &profile_name);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  qos.name(options.name);
  if (!options.discovery_server.empty()) UseDiscoveryServer(options.discovery_server, qos);
  if (!security_dir.empty()) {
    for (const auto& [key, value] : SecurityProperties(security_dir, identity_)) {
      qos.properties().properties().emplace_back(key, value);
    }
    secure_ = impl_->secure = true;
  }
  faults_ = ChainFaultTransports(FaultSpecFromFlagOrEnv(options.faults), qos);
  impl_->participant = factory->create_participant(options.domain_id, qos, &impl_->discovery,
                                                   fdds::StatusMask::none());
  FIREFLEET_THROW_UNLESS(impl_->participant != nullptr || !secure_,
                         "cannot create a secure DDS participant as identity '", identity_,
                         "' from '", security_dir,
                         "': Fast DDS rejected its certificate, key, governance or permissions "
                         "(Fast DDS's log on stdout says which)");
  FIREFLEET_THROW_UNLESS(impl_->participant != nullptr, "cannot create DDS participant on domain ",
                         options.domain_id, " with profile '", profile_name, "'");
  // Partitions: every writer of this participant publishes in its identity's partition (the
  // permissions bind partition agent_K to agent K); readers subscribe to the default partition
  // and "*", which Fast DDS 2.9 matches (fnmatch) against any named partition.
  fdds::PublisherQos pub_qos = fdds::PUBLISHER_QOS_DEFAULT;
  const std::string partition =
      options.writer_partition ? *options.writer_partition : WriterPartitionFor(identity_);
  if (!partition.empty()) pub_qos.partition().push_back(partition.c_str());
  fdds::SubscriberQos sub_qos = fdds::SUBSCRIBER_QOS_DEFAULT;
  sub_qos.partition().push_back("");
  sub_qos.partition().push_back("*");
  impl_->publisher = impl_->participant->create_publisher(pub_qos);
  impl_->subscriber = impl_->participant->create_subscriber(sub_qos);
  FIREFLEET_THROW_UNLESS(impl_->publisher != nullptr && impl_->subscriber != nullptr,
                         "cannot create DDS publisher/subscriber");
}

std::vector<DiscoveredEndpoint> Participant::Discovered() const { return impl_->discovery.Endpoints(); }

Participant::~Participant() {
  if (impl_->participant == nullptr) return;
  impl_->participant->set_listener(nullptr);
  impl_->participant->delete_contained_entities();
  if (faults_) faults_->Stop();  // before Fast DDS destroys the sender resources it holds
  fdds::DomainParticipantFactory::get_instance()->delete_participant(impl_->participant);
}

namespace {

// Reliable writers' heartbeat period (Fast DDS's default is 3 s), and that of writers whose
// acknowledgements someone waits for (TopicQos::prompt_acks).
const eprosima::fastrtps::Duration_t kHeartbeatPeriod(0, 100u * 1000u * 1000u);
const eprosima::fastrtps::Duration_t kPromptHeartbeatPeriod(0, 5u * 1000u * 1000u);

// Instances (keys) a writer or reader may hold: one per agent id, and then some.
constexpr int kMaxInstances = 10001;

void ApplyQos(const TopicQos& q, fdds::ReliabilityQosPolicy& reliability,
              fdds::DurabilityQosPolicy& durability, fdds::HistoryQosPolicy& history,
              fdds::ResourceLimitsQosPolicy& limits) {
  reliability.kind =
      q.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  durability.kind =
      q.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  history.kind = fdds::KEEP_LAST_HISTORY_QOS;
  history.depth = q.depth;
  // Fast DDS defaults to 10 instances per writer/reader: a keyed topic with more agents would
  // silently drop the 11th agent's samples.
  limits.max_instances = kMaxInstances;
  limits.max_samples_per_instance = q.depth;
  limits.max_samples = kMaxInstances * q.depth;
  // Fast DDS preallocates 100 samples of the type's largest size per endpoint; a fused step
  // input (up to 1,024 beacons) is 12 KB, so that was 1.2 MB per writer and 60 MB for a
  // 50-agent fire_server. Start with one history's worth and grow on demand.
  limits.allocated_samples = q.depth;
}

}  // namespace

// ---- writer ------------------------------------------------------------------------------------

struct WriterBase::Impl : public fdds::DataWriterListener {
  Participant::Impl* owner = nullptr;
  Waker* waker = nullptr;
  fdds::DataWriter* writer = nullptr;
  fdds::Publisher* publisher = nullptr;  // the participant's, or this writer's own (partition)
  bool own_publisher = false;

  void on_publication_matched(fdds::DataWriter*,
                              const fdds::PublicationMatchedStatus&) override {
    waker->Notify();
  }
};

WriterBase::WriterBase(Participant& participant, fdds::TopicDataType* type,
                       const std::string& topic, const TopicQos& qos, const std::string& partition)
    : impl_(std::make_unique<Impl>()) {
  impl_->owner = &participant.impl();
  impl_->waker = &participant.waker();
  fdds::Topic* t = impl_->owner->GetTopic(topic, type);
  impl_->publisher = impl_->owner->publisher;
  if (!partition.empty()) {
    fdds::PublisherQos pq = fdds::PUBLISHER_QOS_DEFAULT;
    pq.partition().push_back(partition.c_str());
    impl_->publisher = impl_->owner->participant->create_publisher(pq);
    FIREFLEET_THROW_UNLESS(impl_->publisher != nullptr, "cannot create a DDS publisher in ",
                           "partition ", partition);
    impl_->own_publisher = true;
  }
  fdds::DataWriterQos wq = impl_->publisher->get_default_datawriter_qos();
  ApplyQos(qos, wq.reliability(), wq.durability(), wq.history(), wq.resource_limits());
  // Data-sharing off: a flooded best-effort data-sharing reader crashes Fast DDS 2.9
  // (DataSharingListener::process_new_data); shared memory transport is still used.
  wq.data_sharing().off();
  if (qos.reliable) {
    // No heartbeat piggy-backed on every sample (each one made every reader answer with an
    // ACKNACK and woke two more threads per sample); a periodic heartbeat while samples are
    // unacknowledged still repairs losses, within kHeartbeatPeriod (or the profile's shorter
    // period: the fault-lab profile uses 50 ms). A piggy-backed heartbeat did not bring the
    // acknowledgements sooner; a short period does (TopicQos::prompt_acks).
    wq.reliable_writer_qos().disable_heartbeat_piggyback = true;
    const auto& cap = qos.prompt_acks ? kPromptHeartbeatPeriod : kHeartbeatPeriod;
    auto& period = wq.reliable_writer_qos().times.heartbeatPeriod;
    if (cap < period) period = cap;  // a profile may ask for less

  }
  impl_->writer = impl_->publisher->create_datawriter(t, wq, impl_.get(),
                                                      fdds::StatusMask::publication_matched());
  FIREFLEET_THROW_UNLESS(impl_->writer != nullptr || !participant.secure(),
                         "cannot create DDS writer on ", topic, ": DDS security: identity '",
                         participant.identity(), "' may not publish it in partition '",
                         partition.empty() ? "its own" : partition, "'");
  FIREFLEET_THROW_UNLESS(impl_->writer != nullptr, "cannot create DDS writer on ", topic);
}

WriterBase::~WriterBase() {
  if (impl_->writer != nullptr) {
    impl_->writer->set_listener(nullptr);
    impl_->publisher->delete_datawriter(impl_->writer);
  }
  if (impl_->own_publisher) impl_->owner->participant->delete_publisher(impl_->publisher);
}

int WriterBase::matched() const {
  fdds::PublicationMatchedStatus status;
  impl_->writer->get_publication_matched_status(status);
  return status.current_count;
}

bool WriterBase::WaitForAcks(int timeout_ms) {
  const eprosima::fastrtps::Duration_t timeout(timeout_ms / 1000,
                                               static_cast<std::uint32_t>(timeout_ms % 1000) *
                                                   1000000u);
  return impl_->writer->wait_for_acknowledgments(timeout) == ReturnCode_t::RETCODE_OK;
}

bool WriterBase::WriteRaw(const void* sample) {
  return impl_->writer->write(const_cast<void*>(sample));
}

// ---- reader ------------------------------------------------------------------------------------

struct ReaderBase::Impl : public fdds::DataReaderListener {
  Participant::Impl* owner = nullptr;
  bool secure = false;
  Waker* waker = nullptr;
  fdds::DataReader* reader = nullptr;
  fdds::Subscriber* subscriber = nullptr;  // the participant's, or this reader's own (partition)
  bool own_subscriber = false;
  std::atomic<int> arrived{0};    // samples since the last ResetArrivals()
  std::atomic<int> threshold{1};  // notify when `arrived` reaches this

  void on_data_available(fdds::DataReader*) override {
    const int n = arrived.fetch_add(1) + 1;
    if (n >= threshold.load()) waker->Notify();
  }
  void on_subscription_matched(fdds::DataReader*,
                               const fdds::SubscriptionMatchedStatus&) override {
    waker->Notify();
  }
};

ReaderBase::ReaderBase(Participant& participant, fdds::TopicDataType* type,
                       const std::string& topic, const TopicQos& qos, const std::string& partition)
    : impl_(std::make_unique<Impl>()) {
  impl_->owner = &participant.impl();
  impl_->waker = &participant.waker();
  impl_->secure = participant.secure();
  fdds::Topic* t = impl_->owner->GetTopic(topic, type);
  impl_->subscriber = impl_->owner->subscriber;
  if (!partition.empty()) {
    fdds::SubscriberQos sq = fdds::SUBSCRIBER_QOS_DEFAULT;
    sq.partition().push_back(partition.c_str());
    impl_->subscriber = impl_->owner->participant->create_subscriber(sq);
    FIREFLEET_THROW_UNLESS(impl_->subscriber != nullptr, "cannot create a DDS subscriber in ",
                           "partition ", partition);
    impl_->own_subscriber = true;
  }
  fdds::TopicDescription* description = t;
  fdds::DataReaderQos rq = impl_->subscriber->get_default_datareader_qos();
  ApplyQos(qos, rq.reliability(), rq.durability(), rq.history(), rq.resource_limits());
  rq.data_sharing().off();
  impl_->reader = impl_->subscriber->create_datareader(
      description, rq, impl_.get(),
      fdds::StatusMask::data_available() << fdds::StatusMask::subscription_matched());
  FIREFLEET_THROW_UNLESS(impl_->reader != nullptr || !participant.secure(),
                         "cannot create DDS reader on ", topic, ": DDS security: identity '",
                         participant.identity(), "' may not subscribe to it");
  FIREFLEET_THROW_UNLESS(impl_->reader != nullptr, "cannot create DDS reader on ", topic);
}

ReaderBase::~ReaderBase() {
  if (impl_->reader != nullptr) {
    impl_->reader->set_listener(nullptr);
    impl_->subscriber->delete_datareader(impl_->reader);
  }
  if (impl_->own_subscriber) impl_->owner->participant->delete_subscriber(impl_->subscriber);
}

int ReaderBase::matched() const {
  fdds::SubscriptionMatchedStatus status;
  impl_->reader->get_subscription_matched_status(status);
  return status.current_count;
}

void ReaderBase::ResetArrivals() {
  impl_->threshold.store(std::numeric_limits<int>::max());
  impl_->arrived.store(0);
}

void ReaderBase::NotifyAfter(int n) {
  const int t = std::max(1, n);
  impl_->threshold.store(t);
  // A sample that arrived before the threshold was lowered did not notify: do it now.
  if (impl_->arrived.load() >= t) impl_->waker->Notify();
}

bool ReaderBase::TakeRaw(void* sample, SampleMeta* meta) {
  fdds::SampleInfo info;
  while (impl_->reader->take_next_sample(sample, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;  // disposal / unregistration notices
    if (meta != nullptr) {
      for (int i = 0; i < 16; ++i) meta->writer_guid[i] = info.publication_handle.value[i];
      meta->secure = impl_->secure;
      meta->sender_agent = impl_->secure ? impl_->owner->discovery.SenderAgent(meta->writer_guid) : -1;
    }
    return true;
  }
  return false;
}

}  // namespace firefleet::dds
