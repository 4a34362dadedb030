cmake_minimum_required(VERSION 3.20)
# C is declared because Debian's PCL config drags in VTK, which needs MPI's C target.
project(StickyPillarsOdometry VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(SP_BUILD_TESTS "Build the unit tests" ON)
option(SP_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(SP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(SP_BUILD_TESTS)
  enable_testing()  # before any add_subdirectory: modules such as training/ register tests of their own
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(OpenMP REQUIRED)
find_package(nanoflann REQUIRED)
find_package(embree 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)

# Warnings for our own code only (applied per target through sp_warnings).
add_library(sp_warnings INTERFACE)
target_compile_options(sp_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter
                                             $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>)
if(SP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # Eigen stops trusting malloc's 16-byte alignment under ASan (__SANITIZE_ADDRESS__) and switches to its
  # handmade allocator, which keeps the original pointer just before each block. Debian's PCL and Ceres are
  # not instrumented and allocate with plain malloc, so a PCL cloud freed in our code read 8 bytes before
  # its block (ASan: heap-buffer-overflow in test_registration). ASan's malloc is 16-byte aligned on x86-64;
  # keep the libraries' ABI.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
# libFuzzer targets for every parser of outside data (tests/fuzz/, scripts/fuzz.sh). Needs clang
# (CC=clang CXX=clang++, Debian's clang and libclang-rt-14-dev); every library is instrumented for coverage
# and built with ASan + UBSan, undefined behaviour aborting so that the fuzzer records it.
option(SP_BUILD_FUZZERS "Build the libFuzzer targets (clang only)" OFF)
if(SP_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SP_BUILD_FUZZERS needs clang: cmake -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every module is one static library; includes are rooted at the repository, and at
# <prefix>/include/stickypillars once installed (the same "pipeline/odometry_pipeline.hpp" paths).
include(GNUInstallDirs)
function(sp_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${M_SOURCES})
  target_compile_features(${name} PUBLIC cxx_std_20)  # the headers' standard, for programs built on them
  target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/stickypillars>)
  # The warnings are our build's business: an installed static library must not ask for sp_warnings.
  target_link_libraries(${name} PUBLIC ${M_DEPS} PRIVATE $<BUILD_INTERFACE:sp_warnings>)
endfunction()

add_subdirectory(common)
add_subdirectory(data)
add_subdirectory(simulator)
add_subdirectory(matcher)
add_subdirectory(odometry)
add_subdirectory(mapping)
add_subdirectory(pipeline)
add_subdirectory(evaluation)
add_subdirectory(apps)
option(SP_BUILD_PYTHON "Build the Python modules: training's _spcore, the stickypillars API (needs pybind11-dev, python3-dev)" ON)
if(SP_BUILD_PYTHON)
  # Both modules are built for Debian's /usr/bin/python3 (where python3-torch and numpy live), when
  # pybind11 and python3-dev exist.
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG QUIET)
  if(pybind11_FOUND)
    add_subdirectory(training)
    add_subdirectory(python)
  else()
    message(STATUS "pybind11 not found: the Python modules (_spcore, stickypillars) are not built "
                   "(scripts/setup.sh --with-python)")
  endif()
endif()

# The installable odometry library (docs/embedding.md): cmake --install puts the odometry path's static
# libraries, their headers under include/stickypillars, the shipped weights, the CMake package
# StickyPillarsOdometry (targets sp::common ... sp::pipeline) and stickypillars-odometry.pc under the prefix.
# The simulator, the evaluation and the registration benchmarks stay out: they pull Embree and PCL, and an
# embedding program needs none of them.
include(CMakePackageConfigHelpers)
set(SP_EXPORTED_MODULES common data matcher odometry mapping pipeline)
foreach(module IN LISTS SP_EXPORTED_MODULES)
  add_library(sp::${module} ALIAS sp_${module})  # the installed names in the tree too
  set_target_properties(sp_${module} PROPERTIES EXPORT_NAME ${module})
  install(TARGETS sp_${module} EXPORT StickyPillarsOdometryTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
endforeach()
# Not matcher/analysis nor data/cloud_file.hpp: their libraries (sp_matcher_analysis, sp_cloud_file: PCL)
# are not exported.
install(DIRECTORY ${SP_EXPORTED_MODULES} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/stickypillars
        FILES_MATCHING PATTERN "*.hpp" PATTERN analysis EXCLUDE PATTERN cloud_file.hpp EXCLUDE)
# sp_odom's config layout (header only), for a program that reads sp_odom's YAML files.
install(FILES apps/odom_config.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/stickypillars/apps)
set(SP_INSTALL_WEIGHTS_DIR ${CMAKE_INSTALL_DATADIR}/stickypillars)
install(FILES models/stickypillars.safetensors DESTINATION ${SP_INSTALL_WEIGHTS_DIR})
set(SP_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/StickyPillarsOdometry)
install(EXPORT StickyPillarsOdometryTargets NAMESPACE sp:: DESTINATION ${SP_INSTALL_CMAKEDIR})
configure_package_config_file(cmake/StickyPillarsOdometryConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/StickyPillarsOdometryConfig.cmake
                              INSTALL_DESTINATION ${SP_INSTALL_CMAKEDIR} PATH_VARS SP_INSTALL_WEIGHTS_DIR)
# 0.x: a minor release may change the interface.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/StickyPillarsOdometryConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/StickyPillarsOdometryConfig.cmake
              ${PROJECT_BINARY_DIR}/StickyPillarsOdometryConfigVersion.cmake DESTINATION ${SP_INSTALL_CMAKEDIR})
# The .pc file finds the prefix from its own place (${pcfiledir}), so that an install moved elsewhere, or
# installed with cmake --install --prefix, still points at its own headers and libraries.
file(RELATIVE_PATH SP_PC_TO_PREFIX /${CMAKE_INSTALL_LIBDIR}/pkgconfig /)
string(REGEX REPLACE "/$" "" SP_PC_TO_PREFIX "${SP_PC_TO_PREFIX}")
configure_file(cmake/stickypillars-odometry.pc.in ${PROJECT_BINARY_DIR}/stickypillars-odometry.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/stickypillars-odometry.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

if(SP_BUILD_TESTS)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SP_BUILD_BENCHMARKS)
  add_subdirectory(tests/bench)
endif()
if(SP_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
