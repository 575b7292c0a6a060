# firefleet_idl: C++ types and Fast DDS type support generated from the IDL files by fastddsgen.
# Generated code lives only in the build tree. The command is the house-style one (fastddsgen
# -replace -d DIR -I IDL_DIR, every IDL file), without -typeobject: its generated constructors
# registered every type of the file in Fast DDS's global type registry on each message built
# (docs/perf.md), and nothing here needs type objects (no content filters, none sent).
set(FIREFLEET_IDL_FILES
  agent.idl
  robot.idl
  sensor.idl
  station.idl
  world.idl
)

set(idl_out ${CMAKE_CURRENT_BINARY_DIR}/generated/firefleet/msg)
set(idl_sources)
set(idl_headers)
set(idl_inputs)
foreach(idl ${FIREFLEET_IDL_FILES})
  get_filename_component(stem ${idl} NAME_WE)
  list(APPEND idl_inputs ${CMAKE_CURRENT_SOURCE_DIR}/${idl})
  # fastddsgen 2.3.0 writes <stem>.{h,cxx} (types) and <stem>PubSubTypes.{h,cxx} (type support).
  list(APPEND idl_sources ${idl_out}/${stem}.cxx ${idl_out}/${stem}PubSubTypes.cxx)
  list(APPEND idl_headers ${idl_out}/${stem}.h ${idl_out}/${stem}PubSubTypes.h)
endforeach()

# The list, for the consumers that embed the IDL text (tools/viz/dds: MCAP schemas).
set(FIREFLEET_IDL_FILES ${FIREFLEET_IDL_FILES} PARENT_SCOPE)

add_custom_command(
  OUTPUT ${idl_sources} ${idl_headers}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${idl_out}
  COMMAND ${FASTDDSGEN} -replace -d ${idl_out} -I ${CMAKE_CURRENT_SOURCE_DIR} ${idl_inputs}
  DEPENDS ${idl_inputs}
  COMMENT "fastddsgen: generating C++ for ${FIREFLEET_IDL_FILES}"
  VERBATIM
)

add_library(firefleet_idl ${idl_sources})
# Consumers include "firefleet/msg/agent.h" etc.
target_include_directories(firefleet_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(firefleet_idl PUBLIC fastcdr fastrtps)
# Generated code is not ours to lint.
target_compile_options(firefleet_idl PRIVATE -w)
# Generated code builds as C++17 (Fast-CDR 1.0 headers are ambiguous under C++20 rewritten
# comparisons in some generated code).
set_target_properties(firefleet_idl PROPERTIES CXX_STANDARD 17)
