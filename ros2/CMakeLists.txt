# firefleet_msgs, the ROS 2 interface package of firefleet's IDL types, written into the build
# tree (build/ros2/firefleet_msgs: package.xml, CMakeLists.txt, msg/*.msg) from idl/ by
# idl_to_ros2msg.py, with the MCAP "ros2msg" schema of every type compiled into the viz tools
# (tools/viz/dds/ros2msg_texts.h). Generated, never committed.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)

set(pkg_out ${CMAKE_CURRENT_BINARY_DIR}/firefleet_msgs)
set(idl_inputs)
set(msg_outputs)
foreach(idl ${FIREFLEET_IDL_FILES})
  list(APPEND idl_inputs ${PROJECT_SOURCE_DIR}/idl/${idl})
  # One .msg per struct of the file (the generator writes exactly these).
  file(STRINGS ${PROJECT_SOURCE_DIR}/idl/${idl} structs REGEX "^struct [A-Za-z0-9_]+ {")
  foreach(line ${structs})
    string(REGEX REPLACE "^struct ([A-Za-z0-9_]+) {.*" "\\1" name "${line}")
    list(APPEND msg_outputs ${pkg_out}/msg/${name}.msg)
  endforeach()
endforeach()
set(FIREFLEET_ROS2MSG_CC ${CMAKE_CURRENT_BINARY_DIR}/ros2msg_texts_data.cc)
set(FIREFLEET_ROS2MSG_CC ${FIREFLEET_ROS2MSG_CC} PARENT_SCOPE)
# The types under ROS 2's DDS names, for another vendor's reader (tests/ros2).
set(FIREFLEET_ROS2_DDS_IDL ${CMAKE_CURRENT_BINARY_DIR}/firefleet_msgs_dds.idl)
set(FIREFLEET_ROS2_DDS_IDL ${FIREFLEET_ROS2_DDS_IDL} PARENT_SCOPE)
set(FIREFLEET_ROS2_DDS_TABLE ${CMAKE_CURRENT_BINARY_DIR}/firefleet_msgs_dds_types.c)
set(FIREFLEET_ROS2_DDS_TABLE ${FIREFLEET_ROS2_DDS_TABLE} PARENT_SCOPE)

add_custom_command(
  OUTPUT ${FIREFLEET_ROS2MSG_CC} ${msg_outputs} ${pkg_out}/package.xml ${pkg_out}/CMakeLists.txt
         ${FIREFLEET_ROS2_DDS_IDL} ${FIREFLEET_ROS2_DDS_TABLE}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${pkg_out}/msg
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/idl_to_ros2msg.py
          --msg-dir ${pkg_out}/msg --cc ${FIREFLEET_ROS2MSG_CC} --dds-idl ${FIREFLEET_ROS2_DDS_IDL}
          --dds-table ${FIREFLEET_ROS2_DDS_TABLE} ${idl_inputs}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/firefleet_msgs/package.xml
          ${CMAKE_CURRENT_SOURCE_DIR}/firefleet_msgs/CMakeLists.txt ${pkg_out}/
  DEPENDS ${idl_inputs} idl_to_ros2msg.py firefleet_msgs/package.xml firefleet_msgs/CMakeLists.txt
  COMMENT "idl_to_ros2msg: firefleet_msgs from ${FIREFLEET_IDL_FILES}"
  VERBATIM
)
add_custom_target(firefleet_msgs ALL DEPENDS ${FIREFLEET_ROS2MSG_CC} ${msg_outputs} ${FIREFLEET_ROS2_DDS_IDL})
