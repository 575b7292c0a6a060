# DDS runtime tests: validation unit tests, and multi-process tests that start the real
# binaries (each in a private network namespace where allowed, on its own DDS domain).
add_executable(dds_convert_test
  convert_test.cc
)
target_link_libraries(dds_convert_test PRIVATE firefleet_dds GTest::gtest_main)
gtest_discover_tests(dds_convert_test)

add_executable(dds_multiprocess_test
  multiprocess_test.cc
)
target_link_libraries(dds_multiprocess_test
  PRIVATE firefleet_cli firefleet_dds firefleet_core firefleet_process firefleet_events
          nlohmann_json::nlohmann_json
          GTest::gtest_main)
target_compile_definitions(dds_multiprocess_test PRIVATE
  FIREFLEET_TEST_BIN_DIR="$<TARGET_FILE_DIR:fire_server>")
add_dependencies(dds_multiprocess_test fire_server uav_agent base_station firefleet)

# fire_server's tracker, DDS-free.
add_executable(fire_server_tracker_test
  tracker_test.cc
)
target_link_libraries(fire_server_tracker_test PRIVATE firefleet_fire_server GTest::gtest_main)
gtest_discover_tests(fire_server_tracker_test)

# Robots over DDS: tracked launches, forged poses, a killed robot (docs/robots.md).
add_executable(dds_robots_test
  robots_test.cc
)
target_link_libraries(dds_robots_test
  PRIVATE firefleet_cli firefleet_dds firefleet_core firefleet_process firefleet_events
          nlohmann_json::nlohmann_json
          GTest::gtest_main)
target_compile_definitions(dds_robots_test PRIVATE
  FIREFLEET_TEST_BIN_DIR="$<TARGET_FILE_DIR:fire_server>")
add_dependencies(dds_robots_test fire_server uav_agent base_station firefleet)
foreach(name
    TrackedLaunchMatchesSimDigest
    NoisyTrackedLaunchCompletesWithoutViolations
    ForgedOutsideAndNanPosesAreRejectedAndCounted
    KilledRobotLeavesTheOthersToFinish)
  add_test(NAME DdsRobots.${name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/in_netns.sh $<TARGET_FILE:dds_robots_test>
            --gtest_filter=DdsRobots.${name})
  set_tests_properties(DdsRobots.${name} PROPERTIES TIMEOUT 400 LABELS dds)
endforeach()

# In-process tests of the participant wrapper: partitions and batched wake-ups.
add_executable(dds_participant_test
  participant_test.cc
)
target_link_libraries(dds_participant_test PRIVATE firefleet_dds GTest::gtest_main)
foreach(name
    Partitions.ACameraReaderHearsOnlyItsOwnPartition
    Partitions.AWildcardReaderHearsEveryCamera
    NotifyAfter.WakesOnceWhenTheNthSampleArrives
    NotifyAfter.WakesAtOnceWhenTheSamplesAreAlreadyThere)
  add_test(NAME DdsParticipant.${name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/in_netns.sh $<TARGET_FILE:dds_participant_test>
            --gtest_filter=${name})
  set_tests_properties(DdsParticipant.${name} PROPERTIES TIMEOUT 60 LABELS dds)
endforeach()

# One ctest entry per test, each inside its own network namespace.
set(dds_multiprocess_tests
  BaseStationKilledWhileAgentsWaitThenRestarted
  BoundedLaunchMatchesSim
  DirectRadioEpisodeMatchesInProcessDigest
  FusedRadioEpisodeMatchesInProcessDigest
  FusedRadioLimitedCapacityEpisodeMatchesInProcessDigest
  KilledAgentIsDroppedAndTheEpisodeStillCompletes
  LateAgentIsWaitedForAndTheDigestMatches
  LaunchedEpisodeMatchesInProcessDigest
  LaunchThroughADiscoveryServerMatchesSimAndToolsJoinIt
  LaunchSurvivesRandomKillsAndReportsThem
  LaunchedLimitedCapacityEpisodeMatchesInProcessDigest
  LaunchWithAMissingModelFailsAtOnceWithSimsLine
  LaunchWhoseAgentsAllFailAtStartEndsQuotingTheFirstError
  MadqnLaunchWithAnotherULimitMatchesSim
  WindTerrainAndIgnitionsLaunchMatchesSim
  WindModelLaunchMatchesSim
  RogueCommandsChangeNothing
  HostileFloodOnEveryTopicChangesNothing
  HostileFloodWithDirectRadioChangesNothing
  HostileFloodWithFusedRadioChangesNothing
)
foreach(name ${dds_multiprocess_tests})
  add_test(NAME DdsRuntime.${name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/in_netns.sh $<TARGET_FILE:dds_multiprocess_test>
            --gtest_filter=DdsRuntime.${name})
  set_tests_properties(DdsRuntime.${name} PROPERTIES TIMEOUT 240 LABELS dds)
endforeach()

# An agent with another world than fire_server's stops with one error naming the option.
add_test(NAME DdsRuntime.AnAgentOfAnotherWorldStopsWithOneError
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/in_netns.sh ${CMAKE_CURRENT_SOURCE_DIR}/world_mismatch.sh
          $<TARGET_FILE_DIR:uav_agent> 195)
set_tests_properties(DdsRuntime.AnAgentOfAnotherWorldStopsWithOneError
  PROPERTIES TIMEOUT 120 LABELS dds)

# DDS Security: secure launch, intruders, an agent identity speaking for another, wire capture.
add_executable(dds_security_test
  security_test.cc
)
target_link_libraries(dds_security_test
  PRIVATE firefleet_cli firefleet_dds firefleet_core firefleet_process firefleet_events
          nlohmann_json::nlohmann_json
          GTest::gtest_main)
target_compile_definitions(dds_security_test PRIVATE
  FIREFLEET_TEST_BIN_DIR="$<TARGET_FILE_DIR:fire_server>")
add_dependencies(dds_security_test fire_server uav_agent base_station firefleet)

set(dds_security_tests
  AgentIdentityCannotSpeakForAnotherAgent
  IdentitiesPartitionsAndBadDirectories
  InsecureRunLetsTheSameIntruderIn
  IntruderWithForeignCaIsIgnored
  NoPlaintextOnTheWireWhenSecure
  SecureLaunchMatchesInProcessDigest
  UnauthenticatedIntruderIsIgnored
)
foreach(name ${dds_security_tests})
  add_test(NAME DdsSecurity.${name}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/in_netns.sh $<TARGET_FILE:dds_security_test>
            --gtest_filter=DdsSecurity.${name})
  set_tests_properties(DdsSecurity.${name} PROPERTIES TIMEOUT 300 LABELS dds)
endforeach()
