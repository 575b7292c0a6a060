# firefleet_viz: pictures of episodes and plots of evaluations, drawn with cairo (PNG) and a
# small GIF89a encoder of our own; recordings in SQLite or MCAP (runtime/mcap) and the Foxglove
# messages drawn from them. Depends on the core only; no DDS.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)

add_library(firefleet_viz
  episode_renderer.cc
  episode_view.cc
  foxglove.cc
  gif_writer.cc
  plots.cc
  picture_key.cc
  pose_decimator.cc
  projector.cc
  mcap_recording.cc
  recording.cc
)
target_link_libraries(firefleet_viz
  PUBLIC firefleet_core firefleet_mcap firefleet_robots nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::CAIRO PkgConfig::SQLITE3)

# The DDS side (recordings, the monitor's state, the bridge's topics); the commands on top of it
# are built in tools/ (firefleet_viz_commands).
if(FIREFLEET_WITH_DDS)
  add_subdirectory(dds)
endif()
