# GoogleTest suite: tests/<area>/<unit>_test.cc.
include(GoogleTest)
add_subdirectory(core)
if(FIREFLEET_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
