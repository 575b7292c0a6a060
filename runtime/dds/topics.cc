#include "runtime/dds/topics.h"

#include "firefleet/msg/agentPubSubTypes.h"
#include "firefleet/msg/sensorPubSubTypes.h"
#include "firefleet/msg/stationPubSubTypes.h"
#include "firefleet/msg/worldPubSubTypes.h"

namespace firefleet::dds {

#define FIREFLEET_TOPIC_TYPE(T)                                 \
  template <>                                                   \
  eprosima::fastdds::dds::TopicDataType* NewTopicType<msg::T>() { \
    return new msg::T##PubSubType();                            \
  }

FIREFLEET_TOPIC_TYPE(WorldTick)
FIREFLEET_TOPIC_TYPE(ForestFrame)
FIREFLEET_TOPIC_TYPE(FireAlert)
FIREFLEET_TOPIC_TYPE(EpisodeResult)
FIREFLEET_TOPIC_TYPE(CameraImage)
FIREFLEET_TOPIC_TYPE(Beacon)
FIREFLEET_TOPIC_TYPE(AgentCommand)
FIREFLEET_TOPIC_TYPE(AgentStatus)
FIREFLEET_TOPIC_TYPE(RefillRequest)
FIREFLEET_TOPIC_TYPE(RefillGrant)
FIREFLEET_TOPIC_TYPE(StationInfo)

#undef FIREFLEET_TOPIC_TYPE

}  // namespace firefleet::dds
