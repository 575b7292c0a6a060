// firefleet's message types as ROS 2 interfaces (package firefleet_msgs), generated from idl/ at
// build time (ros2/idl_to_ros2msg.py), so that a recording or a bridge can give each DDS topic an
// MCAP / Foxglove schema of encoding "ros2msg" over the same CDR bytes.
#pragma once

#include <string>
#include <vector>

namespace firefleet::viz {

struct Ros2Msg {
  const char* idl_type;  // e.g. "firefleet::msg::WorldTick"
  const char* name;      // the ROS 2 type, e.g. "firefleet_msgs/msg/WorldTick"
  const char* schema;    // its .msg text, then every type it nests ("MSG: firefleet_msgs/...")
};

// Every struct of idl/, in the order of the files.
const std::vector<Ros2Msg>& Ros2Msgs();

// The entry of `idl_type`. Throws firefleet::Error naming the type when there is none.
const Ros2Msg& Ros2MsgOf(const std::string& idl_type);

}  // namespace firefleet::viz
