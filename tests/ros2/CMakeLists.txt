# The ROS 2 side: firefleet_msgs, as the build writes it (build/ros2/firefleet_msgs, generated from
# idl/), agrees with idl/, both read with Foxglove's parsers (tests/npm/check_msgs.js).
add_test(NAME Ros2Msgs.PackageAgreesWithTheIdl
  COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${CMAKE_BINARY_DIR}/npm/node_modules
          node ${PROJECT_SOURCE_DIR}/tests/npm/check_msgs.js ${CMAKE_BINARY_DIR}/ros2/firefleet_msgs
          ${PROJECT_SOURCE_DIR}/idl)
set_tests_properties(Ros2Msgs.PackageAgreesWithTheIdl PROPERTIES FIXTURES_REQUIRED npm_readers TIMEOUT 60)
