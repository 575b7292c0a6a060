# Python API tests (pytest), one ctest per file so they run in parallel. Each runs the module
# from build/python and the CLI from build/bin, as a user after the README's set-up would.
# gymnasium_vector_test and pettingzoo_test run those libraries' own checks from the unmodified
# copies in ../shared/thirdparty (found from FIREFLEET_SOURCE_ROOT) and skip without them.
execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy"
                RESULT_VARIABLE _python_test_deps OUTPUT_QUIET ERROR_QUIET)
set(python_tests
  api_test
  digest_test
  gymnasium_vector_test
  model_test
  pettingzoo_test
  render_rgb_test
  robotarium_export_test
  robotarium_launch_test
  robotarium_test
  torch_example_test
  vec_env_test
)
foreach(name IN LISTS python_tests)
  if(_python_test_deps EQUAL 0)
    add_test(NAME Python.${name}
      COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider -rs
              ${CMAKE_CURRENT_SOURCE_DIR}/${name}.py)
  else()
    # Fail loudly rather than skip: deploy/install-deps.sh installs both.
    add_test(NAME Python.${name}
      COMMAND ${CMAKE_COMMAND} -E echo
              "${Python3_EXECUTABLE} cannot import pytest and numpy (apt-get install python3-pytest python3-numpy)")
    set_tests_properties(Python.${name} PROPERTIES WILL_FAIL ON)
  endif()
  # pytest exits 5 when a module skipped itself whole (torch_example_test without torch, an
  # optional package of 232 others): ctest reports that as skipped, not passed nor failed.
  set_tests_properties(Python.${name} PROPERTIES
    TIMEOUT 300 LABELS python SKIP_RETURN_CODE 5
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;FIREFLEET_BIN=${CMAKE_BINARY_DIR}/bin;FIREFLEET_SOURCE_ROOT=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
endforeach()
