# Google Benchmark programs (built, not run by ctest).
add_executable(core_bench core_bench.cc)
target_link_libraries(core_bench PRIVATE firefleet_core firefleet_learning benchmark::benchmark)
add_executable(learning_bench learning_bench.cc)
target_link_libraries(learning_bench PRIVATE firefleet_learning benchmark::benchmark)
