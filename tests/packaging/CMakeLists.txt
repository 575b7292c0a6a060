# The Debian packages: built by cpack from this build tree, checked, unpacked into a scratch
# root outside the source tree, and a fleet run from that root alone (label packaging).
# The scratch root is per build tree (several trees may test at once) and removed afterwards.
string(MD5 _pkg_tag "${CMAKE_BINARY_DIR}")
set(FIREFLEET_PKG_ROOT "/tmp/firefleet-packages-${_pkg_tag}/root")

add_test(NAME packaging.packages
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/packages_test.sh ${CMAKE_BINARY_DIR}
          ${FIREFLEET_PKG_ROOT} ${PROJECT_VERSION})
set_tests_properties(packaging.packages PROPERTIES
  LABELS packaging TIMEOUT 300 FIXTURES_SETUP installed_packages)
add_test(NAME packaging.cleanup
  COMMAND ${CMAKE_COMMAND} -E rm -rf "/tmp/firefleet-packages-${_pkg_tag}")
set_tests_properties(packaging.cleanup PROPERTIES
  LABELS packaging FIXTURES_CLEANUP installed_packages)

add_executable(installed_fleet_test
  installed_fleet_test.cc
)
target_link_libraries(installed_fleet_test
  PRIVATE firefleet_campaign_command_lines firefleet_cli firefleet_process
          nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(installed_fleet_test PRIVATE
  FIREFLEET_TEST_BIN_DIR="$<TARGET_FILE_DIR:firefleet>")
add_dependencies(installed_fleet_test fire_server uav_agent base_station firefleet)
foreach(name
    HandStartedNodesReproduceSimFromInstalledFilesOnly
    InstalledLaunchStartsTheInstalledNodes
    WithoutTheSourceTreeOnlyTheInstalledBinaryFindsTheModel)
  add_test(NAME packaging.InstalledFleet.${name}
    COMMAND ${PROJECT_SOURCE_DIR}/tests/dds/in_netns.sh $<TARGET_FILE:installed_fleet_test>
            --gtest_filter=InstalledFleet.${name})
  set_tests_properties(packaging.InstalledFleet.${name} PROPERTIES
    LABELS "packaging;dds" TIMEOUT 240 FIXTURES_REQUIRED installed_packages
    ENVIRONMENT "FIREFLEET_PKG_ROOT=${FIREFLEET_PKG_ROOT}" RESOURCE_LOCK dds_domain_231)
endforeach()

# The multi-host profile template, parsed only (no participant, no packet).
add_executable(profile_template_test
  profile_template_test.cc
)
target_link_libraries(profile_template_test PRIVATE fastrtps GTest::gtest_main)
target_compile_definitions(profile_template_test PRIVATE
  FIREFLEET_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(profile_template_test PROPERTIES LABELS packaging)
