# Tests of firefleet_learning (the Q-network, DQN, model files, the MADQN policy).
add_executable(learning_tests
  adam_test.cc
  dqn_learner_test.cc
  madqn_policy_test.cc
  mlp_test.cc
  model_file_test.cc
  replay_buffer_test.cc
  trainer_test.cc
)
target_link_libraries(learning_tests PRIVATE firefleet_learning GTest::gtest_main)
gtest_discover_tests(learning_tests DISCOVERY_TIMEOUT 60)
