# GoogleTest suite: tests/<area>/<unit>_test.cc.
include(GoogleTest)
add_subdirectory(core)
