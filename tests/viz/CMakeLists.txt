# Tests of pictures, plots, recordings and the monitor (issue 5).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

add_executable(viz_tests
  gif_decoder.cc
  plot_test.cc
  render_test.cc
)
target_link_libraries(viz_tests PRIVATE firefleet_viz firefleet_core PkgConfig::CAIRO GTest::gtest_main)
gtest_discover_tests(viz_tests DISCOVERY_TIMEOUT 60)
