# The command line, defined once (runtime/cli): node command-line round trips, the fleet plan,
# and the layering rule that no node includes the CLI tool.
if(FIREFLEET_WITH_DDS)
  add_executable(cli_command_line_test
    command_line_test.cc
    world_option_table_test.cc
  )
  target_link_libraries(cli_command_line_test PRIVATE firefleet_cli GTest::gtest_main)
  gtest_discover_tests(cli_command_line_test)

  add_executable(cli_fleet_plan_test
    fleet_plan_test.cc
  )
  target_link_libraries(cli_fleet_plan_test PRIVATE firefleet_cli GTest::gtest_main)
  gtest_discover_tests(cli_fleet_plan_test)
endif()

# Nodes (and the runtime libraries) include runtime/..., never tools/.
add_test(NAME Layering.NoNodeIncludesTools
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/no_tools_includes.sh ${PROJECT_SOURCE_DIR})
