# firefleet_viz_dds: the DDS side of the viz tools (record, replay, monitor, recordings as
# pictures). Reuses firefleet_dds's participant, typed readers/writers and topic table.
# The OMG IDL text of every firefleet type, compiled in (MCAP schemas carry it); CMake re-runs
# when an IDL file changes.
set(FIREFLEET_IDL_TEXTS "")
foreach(idl ${FIREFLEET_IDL_FILES})
  set(idl_path ${PROJECT_SOURCE_DIR}/idl/${idl})
  file(READ ${idl_path} idl_text)
  string(APPEND FIREFLEET_IDL_TEXTS "      {\"${idl}\", R\"firefleet_idl(${idl_text})firefleet_idl\"},\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${idl_path})
endforeach()
configure_file(idl_texts.cc.in ${CMAKE_CURRENT_BINARY_DIR}/idl_texts_data.cc @ONLY)

add_library(firefleet_viz_dds
  ${CMAKE_CURRENT_BINARY_DIR}/idl_texts_data.cc
  ${FIREFLEET_ROS2MSG_CC}
  foxglove_view.cc
  idl_texts.cc
  monitor_state.cc
  pose_filter.cc
  recording_view.cc
  sample_json.cc
  topic_bridge.cc
)
target_link_libraries(firefleet_viz_dds
  PUBLIC firefleet_viz firefleet_dds Boost::program_options
  PRIVATE fastrtps fastcdr)
add_dependencies(firefleet_viz_dds firefleet_msgs)
