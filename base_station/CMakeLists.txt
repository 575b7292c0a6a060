# base_station: the refill service node (library) and its thin executable.
add_library(firefleet_base_station
  base_station.cc
  node.cc
)
target_link_libraries(firefleet_base_station
  PUBLIC firefleet_core firefleet_dds firefleet_events firefleet_cli)

add_executable(base_station
  main.cc
)
target_link_libraries(base_station
  PRIVATE firefleet_base_station firefleet_cli)
