# uav_agent: the onboard UAV node. Its DDS-free parts (the peer table, the refill client, the
# rewind buffer, the status throttle, the vehicle runner) are a library of their own, unit
# tested without DDS; the node library wires them to the participant; the executable is a thin
# main.
add_library(firefleet_uav_agent_parts
  peer_table.cc
  vehicle_runner.cc
)
target_link_libraries(firefleet_uav_agent_parts PUBLIC firefleet_core firefleet_robots)

add_library(firefleet_uav_agent
  node.cc
  uav_agent.cc
)
target_link_libraries(firefleet_uav_agent
  PUBLIC firefleet_uav_agent_parts firefleet_core firefleet_robots firefleet_dds firefleet_events
    firefleet_cli
  PRIVATE firefleet_learning)

add_executable(uav_agent
  main.cc
)
target_link_libraries(uav_agent
  PRIVATE firefleet_uav_agent firefleet_cli)
