/* firefleet's types under ROS 2's DDS names as Cyclone DDS descriptors, by their short name
   ("WorldTick" -> firefleet_msgs::msg::dds_::WorldTick_). The table is generated from idl/ by
   ros2/idl_to_ros2msg.py, the descriptors by Cyclone's idlc. */
#ifndef FIREFLEET_TESTS_ROS2_ROS2_TYPES_H_
#define FIREFLEET_TESTS_ROS2_ROS2_TYPES_H_

#include "dds/dds.h"

struct Ros2Type {
  const char* name;
  const dds_topic_descriptor_t* descriptor;
};

/* Ends with {0, 0}. */
extern const struct Ros2Type kRos2Types[];

#endif
