# The user-facing Python API (docs/embedding.md): the module stickypillars over the odometry pipeline and the
# matcher, for numpy arrays. Separate from training's _spcore, which serves the training scripts. Built for
# Debian's /usr/bin/python3 when pybind11 and python3-dev exist (found at the top level).
# The module is a shared object: the static libraries it links must be position independent.
set_target_properties(sp_common sp_data sp_matcher sp_odometry sp_mapping sp_pipeline
                      PROPERTIES POSITION_INDEPENDENT_CODE ON)
pybind11_add_module(stickypillars stickypillars_module.cpp)
target_link_libraries(stickypillars PRIVATE sp_pipeline sp_warnings)
# In <build>/python, where the tests import it from (PYTHONPATH).
set_target_properties(stickypillars PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)

# Debian's /usr/bin/python3 reads <prefix>/lib/python3.X/dist-packages for both /usr and /usr/local (Python's
# tree is under lib/ even where the libraries go to lib/x86_64-linux-gnu).
set(SP_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where cmake --install puts the stickypillars module, relative to the prefix")
install(TARGETS stickypillars LIBRARY DESTINATION ${SP_PYTHON_INSTALL_DIR})

# The API's tests (pytest under /usr/bin/python3) against sp_odom and sp_match on simulated scans.
if(SP_BUILD_TESTS)
  add_test(NAME python_api
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_api PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SP_ODOM_BIN=$<TARGET_FILE:sp_odom>;SP_MATCH_BIN=$<TARGET_FILE:sp_match>;SP_SIMULATE_BIN=$<TARGET_FILE:sp_simulate>;SP_TEST_DIR=${CMAKE_BINARY_DIR}/test_python_api;OMP_NUM_THREADS=1"
    TIMEOUT 600)
endif()
