# Fault-injection tests: the Fast DDS fault transport (delay, jitter, loss, duplication), and
# fire_server restarts from a world checkpoint. Each test runs in its own network namespace
# (tests/dds/in_netns.sh) on its own DDS domain.
add_executable(fault_transport_test
  fault_transport_test.cc
)
target_link_libraries(fault_transport_test PRIVATE firefleet_dds firefleet_core GTest::gtest_main)

set(fault_transport_tests
  FaultSpec.ParsesEveryKeyAndRejectsBadValues
  FaultTransport.WithoutFaultsEverySampleArrivesQuickly
  FaultTransport.DelayHoldsEveryMessage
  FaultTransport.JitterSpreadsTheDelay
  FaultTransport.LossDropsAboutThatFraction
  FaultTransport.DuplicatesAreSentTwiceAndDeliveredOnce
)
foreach(name ${fault_transport_tests})
  add_test(NAME ${name}
    COMMAND ${PROJECT_SOURCE_DIR}/tests/dds/in_netns.sh $<TARGET_FILE:fault_transport_test>
            --gtest_filter=${name})
  # UDP on 127.0.0.1 only: the fault transport cannot chain on shared memory.
  set_tests_properties(${name} PROPERTIES ENVIRONMENT
    FIREFLEET_DDS_PROFILE=${PROJECT_SOURCE_DIR}/deploy/faultlab/firefleet_faults.xml)
  set_tests_properties(${name} PROPERTIES TIMEOUT 60 LABELS faults)
endforeach()

add_executable(server_restart_test
  restart_test.cc
)
target_link_libraries(server_restart_test
  PRIVATE firefleet_cli firefleet_core firefleet_events firefleet_process
          nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(server_restart_test PRIVATE
  FIREFLEET_TEST_BIN_DIR="$<TARGET_FILE_DIR:fire_server>")
add_dependencies(server_restart_test fire_server uav_agent base_station)
add_test(NAME ServerRestart.KilledServerResumesFromCheckpointAndTheDigestMatches
  COMMAND ${PROJECT_SOURCE_DIR}/tests/dds/in_netns.sh $<TARGET_FILE:server_restart_test>
          --gtest_filter=ServerRestart.KilledServerResumesFromCheckpointAndTheDigestMatches)
set_tests_properties(ServerRestart.KilledServerResumesFromCheckpointAndTheDigestMatches
  PROPERTIES TIMEOUT 120 LABELS faults)
add_test(NAME ServerRestart.PacedServerResumesAtItsPace
  COMMAND ${PROJECT_SOURCE_DIR}/tests/dds/in_netns.sh $<TARGET_FILE:server_restart_test>
          --gtest_filter=ServerRestart.PacedServerResumesAtItsPace)
set_tests_properties(ServerRestart.PacedServerResumesAtItsPace
  PROPERTIES TIMEOUT 150 LABELS faults)
add_test(NAME ServerRestart.FreshAgentsInAResumedEpisodeCountTheirLostState
  COMMAND ${PROJECT_SOURCE_DIR}/tests/dds/in_netns.sh $<TARGET_FILE:server_restart_test>
          --gtest_filter=ServerRestart.FreshAgentsInAResumedEpisodeCountTheirLostState)
set_tests_properties(ServerRestart.FreshAgentsInAResumedEpisodeCountTheirLostState
  PROPERTIES TIMEOUT 120 LABELS faults)

# The fault lab's virtual hosts, loss, partitions and caps, measured with plain UDP.
add_executable(fault_lab_test
  lab_test.cc
)
target_link_libraries(fault_lab_test PRIVATE GTest::gtest_main)
target_compile_definitions(fault_lab_test PRIVATE FIREFLEET_SOURCE_ROOT="${PROJECT_SOURCE_DIR}")
set(fault_lab_tests
  FaultLab.HostsReachEachOtherOverTheSwitch
  FaultLab.LinkLossDropsThatFractionAndTheSenderSeesNoError
  FaultLab.PartitionCutsTheGroupOffUntilHealed
  FaultLab.CapHoldsTheLinkNearItsRateBothWays
  FaultLab.CapSparesTheExemptHosts
)
foreach(name ${fault_lab_tests})
  add_test(NAME ${name}
    COMMAND ${PROJECT_SOURCE_DIR}/tests/dds/in_netns.sh $<TARGET_FILE:fault_lab_test>
            --gtest_filter=${name})
  set_tests_properties(${name} PROPERTIES TIMEOUT 60 LABELS faults)
endforeach()

# The campaign's partition cell on lab hosts: given up, taken back after the heal (~1 min).
add_executable(campaign_test
  campaign_test.cc
)
target_link_libraries(campaign_test PRIVATE nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(campaign_test PRIVATE
  FIREFLEET_TEST_BIN_DIR="$<TARGET_FILE_DIR:firefleet>")
add_dependencies(campaign_test firefleet fire_server uav_agent base_station)
add_test(NAME Campaign.PartitionedAgentIsGivenUpAndTakenBackAfterTheHeal
  COMMAND $<TARGET_FILE:campaign_test>)
set_tests_properties(Campaign.PartitionedAgentIsGivenUpAndTakenBackAfterTheHeal
  PROPERTIES TIMEOUT 200 LABELS faults)

# Issue 21's stop-and-continue check: base_station, fire_server and one uav_agent each stopped
# (SIGSTOP) 1.5 s into a lock-step launch with limited tanks and continued 1 s and 3 s later:
# every run exact and equal to `sim` (~1 min).
add_test(NAME StopContinue.AStoppedProcessCostsTimeNotTheOutcome
  COMMAND ${PROJECT_SOURCE_DIR}/tests/dds/in_netns.sh
          ${PROJECT_SOURCE_DIR}/tests/faults/stop_continue.sh $<TARGET_FILE_DIR:firefleet> 189 1 3)
set_tests_properties(StopContinue.AStoppedProcessCostsTimeNotTheOutcome
  PROPERTIES TIMEOUT 300 LABELS faults)

# Lock-step under a CPU and I/O load the test starts (bounded by timeout): 10 launches with
# limited tanks (6 agents, capacity 10), every one exact and equal to `sim` (~2-3 min).
add_test(NAME LoadExact.TenLaunchesUnderLoadAreExactAndEqualToSim
  COMMAND ${PROJECT_SOURCE_DIR}/tests/dds/in_netns.sh
          ${PROJECT_SOURCE_DIR}/tests/faults/load_exact.sh $<TARGET_FILE_DIR:firefleet> 191 10)
set_tests_properties(LoadExact.TenLaunchesUnderLoadAreExactAndEqualToSim
  PROPERTIES TIMEOUT 600 LABELS faults RUN_SERIAL TRUE)
