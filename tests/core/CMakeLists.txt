add_executable(core_tests
  agent_test.cc
  bytes_test.cc
  central_policy_test.cc
  checkpoint_test.cc
  data_paths_test.cc
  evaluator_test.cc
  forest_model_test.cc
  heuristic_test.cc
  ignitions_test.cc
  reward_test.cc
  terrain_test.cc
  wind_terrain_test.cc
  world_test.cc
)
target_link_libraries(core_tests PRIVATE firefleet_core firefleet_learning GTest::gtest_main)
gtest_discover_tests(core_tests DISCOVERY_TIMEOUT 60)
add_subdirectory(learning)
add_subdirectory(robots)
