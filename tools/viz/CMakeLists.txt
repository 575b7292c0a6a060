# firefleet_viz: pictures of episodes and plots of evaluations, drawn with cairo (PNG) and a
# small GIF89a encoder of our own. Depends on the core only; no DDS.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

add_library(firefleet_viz
  episode_renderer.cc
  episode_view.cc
  gif_writer.cc
  plots.cc
)
target_link_libraries(firefleet_viz
  PUBLIC firefleet_core nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::CAIRO)
