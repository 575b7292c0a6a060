# firefleet_cli: the command line, defined once. The world options, parsing and JSON helpers
# (every tool and node), and with DDS one command-line struct per node that its main binds to
# and its launchers turn back into argv (ToArgs), and the plan of a whole fleet's processes
# (fleet_plan.h: every node's command line and the waits they share).
add_library(firefleet_cli
  log.cc
  world_option_table.cc
  world_options.cc
)
target_link_libraries(firefleet_cli
  PUBLIC firefleet_core Boost::program_options nlohmann_json::nlohmann_json)
target_compile_definitions(firefleet_cli PRIVATE FIREFLEET_VERSION="${PROJECT_VERSION}")
if(FIREFLEET_WITH_DDS)
  target_sources(firefleet_cli PRIVATE fleet_plan.cc node_command_lines.cc)
  target_link_libraries(firefleet_cli PUBLIC firefleet_dds_options)
endif()
