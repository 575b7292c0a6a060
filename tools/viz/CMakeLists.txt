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

# The commands that need DDS (record, replay, monitor; render --recording), or stand-ins that
# fail with one clear line when DDS is off. Linked into the firefleet executable.
if(FIREFLEET_WITH_DDS)
  add_subdirectory(dds)
  add_library(firefleet_viz_commands
    ../bridge_command.cc
    ../monitor_command.cc
    ../record_command.cc
    ../replay_command.cc
    ../topic_command.cc
  )
  target_link_libraries(firefleet_viz_commands
    PUBLIC firefleet_viz_dds
    PRIVATE firefleet_tools_common firefleet_foxglove_ws)
else()
  add_library(firefleet_viz_commands
    without_dds.cc
  )
  target_link_libraries(firefleet_viz_commands PUBLIC firefleet_viz)
endif()
