# The firefleet command-line tool.
add_subdirectory(bridge)
add_subdirectory(viz)
# The world options moved to runtime/cli (firefleet_cli); this name stays for older CMake code.
add_library(firefleet_tools_common INTERFACE)
target_link_libraries(firefleet_tools_common INTERFACE firefleet_cli)

# The commands that need DDS (record, replay, monitor, topic, bridge; render --recording), or
# stand-ins that fail with one clear line when DDS is off. Linked into the firefleet executable.
if(FIREFLEET_WITH_DDS)
  add_library(firefleet_viz_commands
    bridge_command.cc
    monitor_command.cc
    record_command.cc
    replay_command.cc
    topic_command.cc
  )
  target_link_libraries(firefleet_viz_commands
    PUBLIC firefleet_viz_dds
    PRIVATE firefleet_tools_common firefleet_foxglove_ws)
else()
  add_library(firefleet_viz_commands
    without_dds.cc
  )
  target_link_libraries(firefleet_viz_commands PUBLIC firefleet_viz)
endif()

# tools/robotarium/main.py, the exported Robotarium experiment, compiled into `firefleet
# robotarium export` (an installed binary needs no source tree to write it).
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/robotarium_main_py.cc
  COMMAND ${CMAKE_COMMAND} -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/robotarium/main.py
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/robotarium_main_py.cc -DNAME=kRobotariumMainPy
          -DNAMESPACE=firefleet::tools -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/robotarium/main.py ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "embedding tools/robotarium/main.py")
add_executable(firefleet
  eval_command.cc
  main.cc
  occupancy_command.cc
  plot_command.cc
  render_command.cc
  robots_eval_command.cc
  robots_options.cc
  robotarium_command.cc
  ${CMAKE_CURRENT_BINARY_DIR}/robotarium_main_py.cc
  sim_command.cc
  table2_command.cc
  train_command.cc
)
target_link_libraries(firefleet PRIVATE firefleet_tools_common firefleet_learning firefleet_robots)
if(FIREFLEET_WITH_DDS)
  # launch, campaign, bench-dds (without DDS: stand-ins in without_dds.cc).
  # The command lines of a campaign cell's processes, testable without running them.
  add_library(firefleet_campaign_command_lines
    campaign_command_lines.cc
  )
  target_link_libraries(firefleet_campaign_command_lines PUBLIC firefleet_cli)
  target_sources(firefleet PRIVATE campaign_command.cc dds_bench_command.cc launch_command.cc)
  target_link_libraries(firefleet
    PRIVATE firefleet_campaign_command_lines firefleet_dds_options firefleet_process
            firefleet_events)
endif()
target_link_libraries(firefleet PRIVATE firefleet_viz firefleet_viz_commands)
