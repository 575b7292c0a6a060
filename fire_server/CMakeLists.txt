# fire_server: the world node. Its DDS-free parts (the agent roster, the beacon relay, the
# robot tracker) are a library of their own, unit tested without DDS; the node library wires
# them to the participant; the executable is a thin main.
add_library(firefleet_fire_server_parts
  beacon_relay.cc
  roster.cc
  tracker.cc
)
target_link_libraries(firefleet_fire_server_parts PUBLIC firefleet_core firefleet_robots)

add_library(firefleet_fire_server
  fire_server.cc
  node.cc
)
target_link_libraries(firefleet_fire_server
  PUBLIC firefleet_fire_server_parts firefleet_core firefleet_robots firefleet_dds firefleet_cli
         firefleet_events)

add_executable(fire_server
  main.cc
)
target_link_libraries(fire_server
  PRIVATE firefleet_fire_server firefleet_cli)
