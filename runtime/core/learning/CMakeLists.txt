# firefleet_learning: Q-network, trainer, model files and the policy factory. Eigen only.
add_library(firefleet_learning
  adam.cc
  dqn_learner.cc
  dqn_trainer.cc
  features.cc
  madqn_policy.cc
  mlp.cc
  model_file.cc
  policy_factory.cc
  replay_buffer.cc
  train_checkpoint.cc
)
target_link_libraries(firefleet_learning PUBLIC firefleet_core Eigen3::Eigen)
