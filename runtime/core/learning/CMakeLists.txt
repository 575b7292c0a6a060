# firefleet_learning: Q-network, trainer, model files and the policy factory. Eigen only.
add_library(firefleet_learning
  policy_factory.cc
)
target_link_libraries(firefleet_learning PUBLIC firefleet_core Eigen3::Eigen)
