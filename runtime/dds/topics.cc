#include "runtime/dds/topics.h"

#include "firefleet/msg/agentPubSubTypes.h"
#include "firefleet/msg/robotPubSubTypes.h"
#include "firefleet/msg/sensorPubSubTypes.h"
#include "firefleet/msg/stationPubSubTypes.h"
#include "firefleet/msg/worldPubSubTypes.h"

namespace firefleet::dds {

// No XTypes type objects (fastddsgen without -typeobject, idl/CMakeLists.txt): none is sent in
// discovery (Fast DDS 2.9 crashed in PDP::check_and_notify_type_discovery building a remote
// DynamicType from them, about 1 run in 10), and the generated code registered the whole IDL
// file's types in a global, mutex-guarded registry in the constructor of every message -- for a
// frame of 50 beacons, 50 registrations per sample (docs/perf.md). Endpoints match on the type
// name, as with any vendor that sends no type information.
#define FIREFLEET_TOPIC_TYPE(T)                                 \
  template <>                                                   \
  eprosima::fastdds::dds::TopicDataType* NewTopicType<msg::T>() { \
    auto* type = new msg::T##PubSubType();                      \
    type->auto_fill_type_object(false);                         \
    type->auto_fill_type_information(false);                    \
    return type;                                                \
  }

FIREFLEET_TOPIC_TYPE(WorldTick)
FIREFLEET_TOPIC_TYPE(ForestFrame)
FIREFLEET_TOPIC_TYPE(FireAlert)
FIREFLEET_TOPIC_TYPE(EpisodeResult)
FIREFLEET_TOPIC_TYPE(CameraImage)
FIREFLEET_TOPIC_TYPE(Beacon)
FIREFLEET_TOPIC_TYPE(RadioFrame)
FIREFLEET_TOPIC_TYPE(AgentCommand)
FIREFLEET_TOPIC_TYPE(AgentStatus)
FIREFLEET_TOPIC_TYPE(RefillRequest)
FIREFLEET_TOPIC_TYPE(RefillGrant)
FIREFLEET_TOPIC_TYPE(StationInfo)
FIREFLEET_TOPIC_TYPE(RobotPose)
FIREFLEET_TOPIC_TYPE(StepInput)

#undef FIREFLEET_TOPIC_TYPE

}  // namespace firefleet::dds
