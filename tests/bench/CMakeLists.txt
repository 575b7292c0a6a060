# Google Benchmark programs (built; ctest runs only the speed guard below).
add_executable(core_bench core_bench.cc)
target_link_libraries(core_bench PRIVATE firefleet_core firefleet_learning benchmark::benchmark)
# Policies side by side on world cells (docs/design.md "The central reference policy"); not run
# by ctest.
add_executable(policy_compare policy_compare.cc)
target_link_libraries(policy_compare PRIVATE firefleet_core firefleet_learning)
add_executable(learning_bench learning_bench.cc)
target_link_libraries(learning_bench PRIVATE firefleet_learning benchmark::benchmark)

# The speed guard: ratios of median CPU times measured in one core_bench run against those
# recorded in docs/perf.md, with a 2.5x tolerance (tests/bench/core_speed_guard.py). ~5 s.
# Only the standard library is needed, so any python3 will do.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME CoreSpeed.RatiosWithinTolerance
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/core_speed_guard.py
            $<TARGET_FILE:core_bench>)
endif()
