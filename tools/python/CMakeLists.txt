# firefleet's Python module: build/python/firefleet/ holds the pure-Python package (copied from
# tools/python/firefleet/) and the compiled firefleet._core, so that after the build
#   PYTHONPATH=build/python python3 -c "import firefleet"
# works. `cmake --install build --component python` installs the package (README).

# The engine under ParallelEnv and VecEnv: N worlds stepped from flat arrays. No Python here.
add_library(firefleet_batched_worlds STATIC
  src/batched_worlds.cc
)
target_link_libraries(firefleet_batched_worlds
  PUBLIC firefleet_core firefleet_learning PRIVATE Threads::Threads)

set(FIREFLEET_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/firefleet)
pybind11_add_module(firefleet_py MODULE src/module.cc src/robots_binding.cc)
target_link_libraries(firefleet_py
  PRIVATE firefleet_batched_worlds firefleet_cli firefleet_robots firefleet_viz)
target_compile_definitions(firefleet_py PRIVATE FIREFLEET_VERSION="${PROJECT_VERSION}")
set_target_properties(firefleet_py PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${FIREFLEET_PYTHON_DIR})

# The Python sources, one explicit list; copied next to _core at build time.
set(FIREFLEET_PYTHON_SOURCES
  firefleet/__init__.py
  firefleet/_options.py
  firefleet/models.py
  firefleet/parallel_env.py
  firefleet/robotarium.py
  firefleet/spaces.py
  firefleet/vec_env.py
)
set(copied)
foreach(src IN LISTS FIREFLEET_PYTHON_SOURCES)
  set(dst ${CMAKE_BINARY_DIR}/python/${src})
  add_custom_command(OUTPUT ${dst}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/${src} ${dst}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${src}
    COMMENT "python: ${src}")
  list(APPEND copied ${dst})
endforeach()
add_custom_target(firefleet_py_sources ALL DEPENDS ${copied})
add_dependencies(firefleet_py firefleet_py_sources)

# Where `cmake --install` puts the package, relative to the install prefix: Debian's python3
# reads <prefix>/lib/python3.X/dist-packages (so the default prefix /usr/local works), other
# interpreters .../site-packages. Set it to an absolute path (e.g. a virtualenv's
# `sysconfig.get_path("platlib")`) to install anywhere else.
if(NOT DEFINED FIREFLEET_PYTHON_INSTALL_DIR)
  set(_site site-packages)
  if(Python3_EXECUTABLE MATCHES "^/usr/bin/")
    set(_site dist-packages)
  endif()
  set(FIREFLEET_PYTHON_INSTALL_DIR
      lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/${_site} CACHE STRING
      "Install directory of the firefleet Python package (relative to the prefix or absolute)")
endif()
install(TARGETS firefleet_py LIBRARY DESTINATION ${FIREFLEET_PYTHON_INSTALL_DIR}/firefleet
        COMPONENT python)
install(FILES ${FIREFLEET_PYTHON_SOURCES} DESTINATION ${FIREFLEET_PYTHON_INSTALL_DIR}/firefleet
        COMPONENT python)
