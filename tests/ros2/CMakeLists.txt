# The ROS 2 side: firefleet_msgs, as the build writes it (build/ros2/firefleet_msgs, generated from
# idl/), agrees with idl/, both read with Foxglove's parsers (tests/npm/check_msgs.js).
add_test(NAME Ros2Msgs.PackageAgreesWithTheIdl
  COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${CMAKE_BINARY_DIR}/npm/node_modules
          node ${PROJECT_SOURCE_DIR}/tests/npm/check_msgs.js ${CMAKE_BINARY_DIR}/ros2/firefleet_msgs
          ${PROJECT_SOURCE_DIR}/idl)
set_tests_properties(Ros2Msgs.PackageAgreesWithTheIdl PROPERTIES FIXTURES_REQUIRED npm_readers TIMEOUT 60)

# Another vendor's reader: Cyclone DDS (Debian's cyclonedds-dev, idlc from cyclonedds-tools)
# reads a --ros2-names fleet under the ROS 2 topic and type names. Without Cyclone the test is
# not built, and the configure step says so.
find_package(CycloneDDS QUIET)
find_program(IDLC idlc)
if(CycloneDDS_FOUND AND IDLC)
  enable_language(C)
  set(cyclone_out ${CMAKE_CURRENT_BINARY_DIR}/cyclone)
  add_custom_command(
    OUTPUT ${cyclone_out}/firefleet_msgs_dds.c ${cyclone_out}/firefleet_msgs_dds.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${cyclone_out}
    COMMAND ${IDLC} -l c -o ${cyclone_out} ${FIREFLEET_ROS2_DDS_IDL}
    DEPENDS ${FIREFLEET_ROS2_DDS_IDL} firefleet_msgs
    COMMENT "idlc: Cyclone DDS types of firefleet_msgs (ROS 2 DDS names)"
    VERBATIM
  )
  add_executable(cyclone_ros2_reader
    cyclone_reader.c
    ${cyclone_out}/firefleet_msgs_dds.c
    ${FIREFLEET_ROS2_DDS_TABLE}
  )
  add_dependencies(cyclone_ros2_reader firefleet_msgs)
  target_include_directories(cyclone_ros2_reader PRIVATE ${cyclone_out} ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(cyclone_ros2_reader PRIVATE CycloneDDS::ddsc)
  set_target_properties(cyclone_ros2_reader PROPERTIES C_STANDARD 11)
  add_test(NAME ros2_names_cyclone
    COMMAND sh ${PROJECT_SOURCE_DIR}/tests/dds/in_netns.sh
            bash ${CMAKE_CURRENT_SOURCE_DIR}/cyclone_test.sh $<TARGET_FILE:firefleet>
            $<TARGET_FILE:cyclone_ros2_reader> 177)
  set_tests_properties(ros2_names_cyclone PROPERTIES LABELS dds TIMEOUT 240)
else()
  message(STATUS "Cyclone DDS or idlc not found (deploy/install-deps.sh): no ros2_names_cyclone test")
endif()
