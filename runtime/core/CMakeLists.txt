# firefleet_core: the simulation and learning core. Pure C++ + Eigen, no DDS.
add_library(firefleet_core
  bounds.cc
  brain.cc
  camera_image.cc
  cell_set.cc
  central_policy.cc
  checkpoint.cc
  data_paths.cc
  evaluator.cc
  forest.cc
  geometry.cc
  heuristic.cc
  nearest_agents.cc
  observation.cc
  reward.cc
  simulator.cc
  terrain.cc
  world.cc
)
target_include_directories(firefleet_core PUBLIC ${FIREFLEET_SOURCE_ROOT})
target_link_libraries(firefleet_core PUBLIC Eigen3::Eigen PRIVATE Threads::Threads)
target_compile_definitions(firefleet_core PUBLIC
  FIREFLEET_SOURCE_ROOT="${FIREFLEET_SOURCE_ROOT}")

# Learning (MLP, DQN, model files, policy factory) also depends on Eigen only.
add_subdirectory(learning)
add_subdirectory(robots)
