# firefleet_msgs: the ROS 2 side of firefleet's IDL types (colcon build in a ROS 2 workspace).
# msg/ is written by firefleet's build from idl/ (ros2/idl_to_ros2msg.py); the list below is
# every struct of idl/ (tests/ros2 checks that it is).
cmake_minimum_required(VERSION 3.8)
project(firefleet_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  msg/AgentCommand.msg
  msg/AgentStatus.msg
  msg/Beacon.msg
  msg/BeaconPosition.msg
  msg/CameraImage.msg
  msg/EpisodeResult.msg
  msg/FireAlert.msg
  msg/ForestFrame.msg
  msg/RadioFrame.msg
  msg/RefillGrant.msg
  msg/RefillRequest.msg
  msg/RobotPose.msg
  msg/StationInfo.msg
  msg/StepInput.msg
  msg/WorldTick.msg
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
