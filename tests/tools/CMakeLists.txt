# Tools logic that runs without processes: the campaign cells' command lines.
add_executable(campaign_command_lines_test
  campaign_command_lines_test.cc
)
target_link_libraries(campaign_command_lines_test
  PRIVATE firefleet_campaign_command_lines GTest::gtest_main)
gtest_discover_tests(campaign_command_lines_test)

# Foxglove's npm readers, pinned by tests/npm/package-lock.json, installed by the set-up step
# (deploy/install-deps.sh runs deploy/npm-checks.sh) into FIREFLEET_NPM_DIR: no test downloads.
# The tests that use them are skipped, saying why, when they are absent.
set(FIREFLEET_NPM_DIR "${PROJECT_SOURCE_DIR}/build/npm" CACHE PATH
    "where deploy/install-deps.sh installed the npm readers (its FIREFLEET_NPM_DIR)")

# A shell test of the firefleet executable in a private network namespace on DDS domain DOMAIN:
# SCRIPT FIREFLEET [NODE_MODULES] DOMAIN, label dds; NPM: it needs the npm readers.
function(firefleet_netns_test name script domain timeout)
  cmake_parse_arguments(arg "NPM;SERIAL" "" "" ${ARGN})
  set(node_modules)
  if(arg_NPM)
    set(node_modules ${FIREFLEET_NPM_DIR}/node_modules)
  endif()
  add_test(NAME ${name}
    COMMAND sh ${PROJECT_SOURCE_DIR}/tests/dds/in_netns.sh
            bash ${CMAKE_CURRENT_SOURCE_DIR}/${script} $<TARGET_FILE:firefleet> ${node_modules} ${domain})
  set_tests_properties(${name} PROPERTIES LABELS dds TIMEOUT ${timeout})
  if(arg_NPM)
    set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
  endif()
  if(arg_SERIAL)
    set_tests_properties(${name} PROPERTIES RUN_SERIAL TRUE)
  endif()
endfunction()

# A launch recorded as MCAP and SQLite, checked by those readers; a killed MCAP recorder. Alone,
# like RecordLaunch (every tick must arrive).
firefleet_netns_test(mcap_record_launch mcap_record_test.sh 222 300 NPM SERIAL)
# firefleet topic list | echo | hz against a short paced launch.
firefleet_netns_test(topic_command topic_test.sh 223 120)
# firefleet bridge --foxglove with Foxglove's client from npm.
firefleet_netns_test(bridge_foxglove bridge_test.sh 224 120 NPM)

# Clean output and configuration (issue 12): --json - is JSON alone, --version, --quiet, a JSON
# result's config block and a --dump-config file read back, the nodes' --log-level. No DDS.
add_test(NAME cli_output
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_output_test.sh $<TARGET_FILE:firefleet>)
set_tests_properties(cli_output PROPERTIES TIMEOUT 120)

# --ros2-names: launch equals sim; the topics under ROS 2's names and types, recorded and decoded.
firefleet_netns_test(ros2_names ros2_names_test.sh 176 240 NPM)

# Foxglove Studio 1.48 in headless Chromium opens a recording and a live bridge (issue 23 part 4);
# the screenshots stay in build/test-outputs/viewer. Skipped when chromium is not installed.
add_test(NAME viewer_foxglove_studio
  COMMAND sh ${PROJECT_SOURCE_DIR}/tests/dds/in_netns.sh
          bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer_test.sh $<TARGET_FILE:firefleet>
          ${CMAKE_BINARY_DIR}/npm/node_modules 179 ${CMAKE_BINARY_DIR}/test-outputs/viewer)
set_tests_properties(viewer_foxglove_studio PROPERTIES LABELS dds TIMEOUT 300
  FIXTURES_REQUIRED npm_readers SKIP_RETURN_CODE 77)
