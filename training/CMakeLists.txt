# The Python module over the C++ core; built when pybind11 and Debian's python3-dev exist (found at the
# top level, for Debian's /usr/bin/python3, where training runs with python3-torch).
# The module is a shared object: the static libraries it links must be position independent.
set_target_properties(sp_common sp_data sp_matcher sp_matcher_analysis PROPERTIES POSITION_INDEPENDENT_CODE ON)
pybind11_add_module(_spcore bindings.cpp augment.cpp)
target_include_directories(_spcore PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(_spcore PRIVATE sp_matcher_analysis sp_warnings)
# In <build>/training, where sptrain.core() looks for it (SP_BUILD_DIR, else ./build).
set_target_properties(_spcore PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/training)

# The Python tests (pytest under /usr/bin/python3) are part of the suite when the module is built.
if(SP_BUILD_TESTS)
  add_test(NAME python_training
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_training PROPERTIES ENVIRONMENT "SP_BUILD_DIR=${CMAKE_BINARY_DIR};OMP_NUM_THREADS=1"
                                                  TIMEOUT 900)
endif()
