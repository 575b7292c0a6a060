<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>firefleet_msgs</name>
  <version>0.4.0</version>
  <description>
    firefleet's DDS message types as ROS 2 interfaces, so that ROS 2 tools (ros2 topic, ros2 bag)
    read a firefleet deployment started with --ros2-names. msg/*.msg is generated from firefleet's
    idl/*.idl by its build (ros2/idl_to_ros2msg.py); copy the package the build writes
    (build/ros2/firefleet_msgs) into a colcon workspace.
  </description>
  <maintainer email="firefleet@example.invalid">firefleet</maintainer>
  <license>MIT</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
