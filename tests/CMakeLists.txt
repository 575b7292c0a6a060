# GoogleTest suite: tests/<area>/<unit>_test.cc.
include(GoogleTest)
add_subdirectory(core)
add_subdirectory(viz)
add_subdirectory(dds)
add_subdirectory(faults)
if(FIREFLEET_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
